#version 450
// Dear ImGui vertices (ImDrawVert: pos, uv, RGBA8 colour) -> clip space. ImGui's y grows
// downwards; the image's row 0 is the bottom, so y is flipped here.
layout(location = 0) in vec2 in_pos;
layout(location = 1) in vec2 in_uv;
layout(location = 2) in vec4 in_color;
layout(location = 0) uniform vec2 u_display_size;
out vec2 v_uv;
out vec4 v_color;
void main() {
  v_uv = in_uv;
  v_color = in_color;
  vec2 ndc = in_pos / u_display_size * 2.0 - 1.0;
  gl_Position = vec4(ndc.x, -ndc.y, 0.0, 1.0);
}
