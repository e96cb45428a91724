#version 330 core
// The detector: I = I0 exp(-(background + instruments + iodine)), quantum noise for the quanta
// a pixel gets per pulse (Poisson, as a Gaussian of variance N: N is tens to thousands), then
// the log transform back to line integrals. Collimator blades stop the beam outside the field.
uniform sampler2D u_bg;     // R: background line integral
uniform sampler2D u_line;   // R: instruments, G: iodine
uniform float u_iodine;     // weight of the iodine channel (0 for a mask without contrast)
uniform float u_quanta;     // quanta per pixel per pulse with no patient; 0: no noise
uniform uint u_seed;
uniform uint u_frame;
uniform vec2 u_open;        // collimator opening, half-widths in pixels from the centre
uniform vec2 u_centre;      // image centre in pixels
out vec4 o_log;

uint Hash(uint x) {  // lowbias32 (C. Wellons)
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 line = texelFetch(u_line, p, 0).rg;
  float L = texelFetch(u_bg, p, 0).r + line.r + u_iodine * line.g;
  vec2 off = abs(gl_FragCoord.xy - u_centre);
  if (off.x > u_open.x || off.y > u_open.y) L += 12.0;  // lead blades
  if (u_quanta > 0.0) {
    float n = u_quanta * exp(-L);
    uint h = Hash(uint(p.x) + Hash(uint(p.y) + Hash(u_frame + Hash(u_seed))));
    float u1 = (float(h >> 8) + 0.5) / 16777216.0;
    float u2 = (float(Hash(h) >> 8) + 0.5) / 16777216.0;
    float g = sqrt(-2.0 * log(u1)) * cos(6.2831853 * u2);
    L = -log(max(n + sqrt(n) * g, 0.5) / u_quanta);
  }
  o_log = vec4(L, 0.0, 0.0, 0.0);
}
