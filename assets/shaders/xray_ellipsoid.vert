#version 330 core
// An ellipsoid's bounding box (instanced unit cube), for the ray chord in xray_ellipsoid.frag.
layout(location = 0) in vec3 a_corner;  // [0,1]^3
layout(location = 1) in vec3 a_c;
layout(location = 2) in vec3 a_ax;
layout(location = 3) in vec3 a_ay;
layout(location = 4) in vec3 a_az;
layout(location = 5) in vec2 a_shell;   // inner scale, mu (1/m)
uniform mat4 u_clip;
uniform vec3 u_origin;
out vec3 v_pos;
flat out vec3 v_c;
flat out mat3 v_inv;      // patient -> unit sphere
flat out vec2 v_shell;
void main() {
  vec3 c = a_c - u_origin;
  vec3 pos = c + a_ax * (2.0 * a_corner.x - 1.0) + a_ay * (2.0 * a_corner.y - 1.0) + a_az * (2.0 * a_corner.z - 1.0);
  v_pos = pos;
  v_c = c;
  v_inv = inverse(mat3(a_ax, a_ay, a_az));
  v_shell = a_shell;
  gl_Position = u_clip * vec4(pos, 1.0);
}
