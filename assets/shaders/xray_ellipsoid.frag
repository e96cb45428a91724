#version 330 core
// Chord of the pixel's ray through an ellipsoid (or a shell between it and a scaled copy), in the
// unit sphere's space where the ray parameter stays the patient's metres.
flat in vec3 v_c;
flat in mat3 v_inv;
flat in vec2 v_shell;
uniform vec3 u_src;
uniform vec3 u_det, u_du, u_dv;  // detector centre (relative to the origin), its axes times the pixel size
uniform vec2 u_half;             // half the target's size in pixels
out vec4 o_line;
flat in vec4 v_scale;  // what one unit of mu t adds to each channel (the vertex shader: by pass and material)

vec4 Out(float mut) { return v_scale * mut; }
void main() {
  vec2 f = gl_FragCoord.xy - u_half;
  vec3 dir = normalize(u_det + u_du * f.x + u_dv * f.y - u_src);
  vec3 o = v_inv * (u_src + dir * dot(v_c - u_src, dir) - v_c);
  vec3 d = v_inv * dir;
  float A = dot(d, d), B = dot(o, d), oo = dot(o, o);
  float disc = B * B - A * (oo - 1.0);
  if (disc <= 0.0) discard;
  float t = 2.0 * sqrt(disc) / A;
  float k = v_shell.x;
  if (k > 0.0) {
    float di = B * B - A * (oo - k * k);
    if (di > 0.0) t -= 2.0 * sqrt(di) / A;
  }
  o_line = Out(v_shell.y * t);
}
