#version 330 core
// Chord of the pixel's ray through a tube piece (an annulus between two mitre planes), times its
// attenuation, added into a line-integral target as the pass asks (Out: iodine, bins, or the background paths).
flat in vec3 v_p0, v_p1, v_a, v_n0, v_n1;
flat in vec3 v_rmu;
uniform vec3 u_src;
uniform vec3 u_det, u_du, u_dv;  // detector centre (relative to the origin), its axes times the pixel size
uniform vec2 u_half;             // half the target's size in pixels
out vec4 o_line;
flat in vec4 v_scale;  // what one unit of mu t adds to each channel (the vertex shader: by pass and material)

vec4 Out(float mut) { return v_scale * mut; }

float Chord(vec3 op, vec3 dp, float A, float B, float r, float lo, float hi) {
  float C = dot(op, op) - r * r;
  if (A < 1e-10) return C < 0.0 ? max(hi - lo, 0.0) : 0.0;
  float disc = B * B - A * C;
  if (disc <= 0.0) return 0.0;
  float s = sqrt(disc);
  return max(0.0, min((-B + s) / A, hi) - max((-B - s) / A, lo));
}

void main() {
  vec2 f = gl_FragCoord.xy - u_half;
  vec3 dir = normalize(u_det + u_du * f.x + u_dv * f.y - u_src);
  // local origin: the ray's closest point to p0 (keeps float precision 0.75 m from the source)
  vec3 o = u_src + dir * dot(v_p0 - u_src, dir) - v_p0;
  float lo = -1.0, hi = 1.0;
  // keep dot(x, n0) >= 0 and dot(x - (p1 - p0), n1) <= 0
  float d0 = dot(dir, v_n0), o0 = dot(o, v_n0);
  float d1 = dot(dir, v_n1), o1 = dot(o - (v_p1 - v_p0), v_n1);
  if (abs(d0) > 1e-9) { float t = -o0 / d0; if (d0 > 0.0) lo = max(lo, t); else hi = min(hi, t); }
  else if (o0 < 0.0) discard;
  if (abs(d1) > 1e-9) { float t = -o1 / d1; if (d1 < 0.0) lo = max(lo, t); else hi = min(hi, t); }
  else if (o1 > 0.0) discard;
  if (hi <= lo) discard;
  vec3 op = o - dot(o, v_a) * v_a, dp = dir - dot(dir, v_a) * v_a;
  float A = dot(dp, dp), B = dot(op, dp);
  float t = Chord(op, dp, A, B, v_rmu.x, lo, hi);
  if (v_rmu.y > 0.0) t -= Chord(op, dp, A, B, v_rmu.y, lo, hi);
  if (t <= 0.0) discard;
  o_line = Out(v_rmu.z * t);
}
