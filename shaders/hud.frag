#version 450
// The HUD is drawn over the scene-linear image: ImGui's colours are used as linear values.
layout(binding = 0) uniform sampler2D u_font;
in vec2 v_uv;
in vec4 v_color;
layout(location = 0) out vec4 out_color;
void main() { out_color = v_color * texture(u_font, v_uv); }
