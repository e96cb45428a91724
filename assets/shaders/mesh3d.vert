#version 330 core
// The 3D view's surfaces: position, normal and colour per vertex.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_colour;
uniform mat4 u_mvp;
out vec3 v_normal;
out vec4 v_colour;
out vec3 v_pos;
void main() {
  v_normal = a_normal;
  v_colour = a_colour;
  v_pos = a_pos;
  gl_Position = u_mvp * vec4(a_pos, 1.0);
}
