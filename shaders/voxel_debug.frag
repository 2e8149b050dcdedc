#version 450 core
in vec3 gs_color;
layout(location = 0) out vec4 out_color;
void main() {
  out_color = vec4(clamp(gs_color, vec3(0.0), vec3(65504.0)), 1.0);
}
