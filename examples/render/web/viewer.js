// prt's WebGL viewer: the page `prt-render --html OUT.html` writes (examples/render/web/, embedded
// into prt-render at build time; docs/webgl.md). It draws a bake with WebGL2 by the same sum
// L_k T_k as prt-render's shaders (examples/render/renderer.cpp), with the same exact sRGB
// curve and exposure, and turns the environment about +y by the Ivanic-Ruedenberg recurrence
// that prt_sh_rotate runs (lib/sh/rotate.cpp), at any order.
//
// The data come in the page's <script id="prt-data" type="application/json"> (written by
// examples/render/html.cpp): numbers, and base64 of little-endian typed arrays:
//   positions  float32, vertices x 3          indices  uint16 or uint32 (indexType), triangles x 3
//              (indexType "none" for texel bakes: one vertex per corner, drawn unindexed, and
//              uv float32, vertices x 2: each corner's UV of the bake's set)
//   light      the light's rgb[3k + c], (lightOrder+1)^2 x 3 doubles (the file's, unrotated)
//   camera     eye, target, up, fov (degrees), fovHorizontal: prt-render's camera for these flags
//   modes[i]   name, order (drawn: min(transport, light)), channels (1 or 3), scale (albedo/pi
//              or 1: [r, g, b] for every vertex, or scaleArray float32 vertices x 3), steps
//              (channels x (order+1)^2 floats) and transport: int16, [vertex][channel][k];
//              T = step[c][k] * q (per-coefficient scale: the step is max |T| / 32767). A texel
//              bake's mode has texels {width, height, layers} and its transport is the texture:
//              int16 [channel][layer][row from the bottom][x][4], coefficients 4j..4j+3 in layer
//              j, drawn per fragment (bilinear) as prt-render --texels does.
// URL parameters (hash or query, for tests and links): mode=NAME|INDEX, rotate=DEG,
// exposure=EV, background=0|1, aa=0|1 (multisampling), ui=0 (no panel), path=buffer (order 2
// through the texture too, not the homework's mat3 attributes: prt-render --buffer), selftest=1
// (checks the rotation against the SH basis and logs the worst error).
// Once the first frame is drawn: document.title ends in " [drawn]", <html data-prt-state="drawn">
// and the console gets "prt-webgl: first frame drawn". Any error: data-prt-state="error", the
// panel shows it and the console gets "prt-webgl: error: ...".
'use strict';

(function () {
  const root = document.documentElement;
  const statusLine = document.getElementById('prt-status');
  let failed = false;

  function fail(message) {
    if (failed) return;
    failed = true;
    root.dataset.prtState = 'error';
    document.title = 'prt: error';
    if (statusLine) statusLine.textContent = 'error: ' + message;
    console.error('prt-webgl: error: ' + message);
  }
  window.addEventListener('error', (e) => fail(e.message || String(e)));

  // --- data ---------------------------------------------------------------------------------------

  function bytes(base64) {
    const s = atob(base64);
    const u = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) u[i] = s.charCodeAt(i);
    return u.buffer;
  }

  function params() {
    const p = new URLSearchParams(location.search);
    const h = new URLSearchParams(location.hash.replace(/^#/, ''));
    for (const [k, v] of h) p.set(k, v);
    return p;
  }

  // --- SH rotation (docs/rotation.md): Ivanic-Ruedenberg in their basis, then (-1)^(m+m') --------

  // sin and cos of an angle in degrees, exact at multiples of 90 (as lib/sh/rotate.cpp).
  function sincosDegrees(degrees) {
    let r = degrees % 360;
    if (r < 0) r += 360;
    if (r >= 360) r = 0;
    const q = Math.floor(r / 90 + 0.5);
    const t = (r - 90 * q) * (Math.PI / 180);
    const st = Math.sin(t), ct = Math.cos(t);
    switch (q % 4) {
      case 0: return [st, ct];
      case 1: return [ct, -st];
      case 2: return [-st, -ct];
      default: return [-ct, st];
    }
  }

  // Right-handed rotation by `degrees` about the unit axis (x, y, z), row-major (Rodrigues).
  function rotationAxisAngle(x, y, z, degrees) {
    const [s, c] = sincosDegrees(degrees);
    const t = 1 - c;
    return [c + t * x * x, t * x * y - s * z, t * x * z + s * y,
            t * x * y + s * z, c + t * y * y, t * y * z - s * x,
            t * x * z - s * y, t * y * z + s * x, c + t * z * z];
  }

  // A band block, (2l+1)^2 row-major, entry (m, m') at (m+l)(2l+1) + (m'+l).
  function at(block, l, m, mp) { return block[(m + l) * (2 * l + 1) + (mp + l)]; }

  function irP(r1, prev, l, i, a, b) {
    const p = l - 1;
    if (b === l) return at(r1, 1, i, 1) * at(prev, p, a, l - 1) - at(r1, 1, i, -1) * at(prev, p, a, -l + 1);
    if (b === -l) return at(r1, 1, i, 1) * at(prev, p, a, -l + 1) + at(r1, 1, i, -1) * at(prev, p, a, l - 1);
    return at(r1, 1, i, 0) * at(prev, p, a, b);
  }

  function irBand(r1, prev, l) {
    const out = new Float64Array((2 * l + 1) * (2 * l + 1));
    for (let m = -l; m <= l; ++m) {
      const am = Math.abs(m), d = m === 0;
      for (let n = -l; n <= l; ++n) {
        const denom = Math.abs(n) === l ? (2 * l) * (2 * l - 1) : (l + n) * (l - n);
        const u = Math.sqrt((l + m) * (l - m) / denom);
        const v = 0.5 * Math.sqrt((d ? 2 : 1) * (l + am - 1) * (l + am) / denom) * (d ? -1 : 1);
        const w = d ? 0 : -0.5 * Math.sqrt((l - am - 1) * (l - am) / denom);
        let sum = 0;
        if (u !== 0) sum += u * irP(r1, prev, l, 0, m, n);
        if (v !== 0) {
          let V;
          if (m === 0) V = irP(r1, prev, l, 1, 1, n) + irP(r1, prev, l, -1, -1, n);
          else if (m > 0) V = m === 1 ? Math.SQRT2 * irP(r1, prev, l, 1, 0, n)
                                      : irP(r1, prev, l, 1, m - 1, n) - irP(r1, prev, l, -1, -m + 1, n);
          else V = m === -1 ? Math.SQRT2 * irP(r1, prev, l, -1, 0, n)
                            : irP(r1, prev, l, 1, m + 1, n) + irP(r1, prev, l, -1, -m - 1, n);
          sum += v * V;
        }
        if (w !== 0) {
          const W = m > 0 ? irP(r1, prev, l, 1, m + 1, n) + irP(r1, prev, l, -1, -m - 1, n)
                          : irP(r1, prev, l, 1, m - 1, n) - irP(r1, prev, l, -1, -m + 1, n);
          sum += w * W;
        }
        out[(m + l) * (2 * l + 1) + (n + l)] = sum;
      }
    }
    return out;
  }

  // out[C k + c] = sum over band(k) of M(R)[k][k'] in[C k' + c]: what prt_sh_rotate computes
  // (the same products in the same order), for a rotation r (row-major).
  function shRotate(order, channels, r, input) {
    const C = channels, out = new Float64Array(input.length);
    for (let c = 0; c < C; ++c) out[c] = input[c];
    if (order <= 0) return out;
    const p = [1, 2, 0];  // their band 1 is (y, z, x)
    const r1 = new Float64Array(9);
    for (let i = 0; i < 3; ++i)
      for (let j = 0; j < 3; ++j) r1[3 * i + j] = r[3 * p[i] + p[j]];
    const apply = (block, l) => {
      const n = 2 * l + 1, k0 = l * l;
      for (let i = 0; i < n; ++i)
        for (let c = 0; c < C; ++c) {
          let sum = 0;
          for (let j = 0; j < n; ++j) {
            const m = ((i + j) & 1) ? -block[i * n + j] : block[i * n + j];
            sum += m * input[C * (k0 + j) + c];
          }
          out[C * (k0 + i) + c] = sum;
        }
    };
    apply(r1, 1);
    let last = r1;
    for (let l = 2; l <= order; ++l) {
      last = irBand(r1, last, l);
      apply(last, l);
    }
    return out;
  }

  // The real SH basis of docs/conventions.md section 1 at a unit direction, by the recurrence of
  // lib/sh/sh.hpp (and the background shader): for the self-test only.
  function shEval(order, x, y, z) {
    const out = new Float64Array((order + 1) * (order + 1));
    let qmm = 0.28209479177387814, cr = 1, ci = 0;
    for (let m = 0; m <= order; ++m) {
      if (m > 0) {
        qmm *= -Math.sqrt((2 * m + 1) / (2 * m));
        const nr = cr * x - ci * y;
        ci = cr * y + ci * x;
        cr = nr;
      }
      let q2 = 0, q1 = qmm;
      for (let l = m; l <= order; ++l) {
        let q;
        if (l === m) q = qmm;
        else if (l === m + 1) q = Math.sqrt(2 * m + 3) * z * qmm;
        else {
          const a = Math.sqrt((4 * l * l - 1) / (l * l - m * m));
          const b = Math.sqrt(((l - 1) * (l - 1) - m * m) / (4 * (l - 1) * (l - 1) - 1));
          q = a * (z * q1 - b * q2);
        }
        if (l > m) { q2 = q1; q1 = q; }
        const k = l * (l + 1);
        if (m === 0) out[k] = q;
        else { out[k + m] = Math.SQRT2 * q * cr; out[k - m] = Math.SQRT2 * q * ci; }
      }
    }
    return out;
  }

  // max |M(R) Y(w) - Y(R w)| over a few rotations and directions (a fixed pseudo-random sequence).
  function selfTest(order) {
    let seed = 12345;
    const rnd = () => (seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648;
    let worst = 0;
    for (let t = 0; t < 8; ++t) {
      let ax = rnd() - 0.5, ay = rnd() - 0.5, az = rnd() - 0.5;
      const len = Math.hypot(ax, ay, az);
      const r = rotationAxisAngle(ax / len, ay / len, az / len, 360 * rnd());
      let wx = rnd() - 0.5, wy = rnd() - 0.5, wz = rnd() - 0.5;
      const wl = Math.hypot(wx, wy, wz);
      wx /= wl, wy /= wl, wz /= wl;
      const rotated = shRotate(order, 1, r, shEval(order, wx, wy, wz));
      const direct = shEval(order, r[0] * wx + r[1] * wy + r[2] * wz, r[3] * wx + r[4] * wy + r[5] * wz,
                            r[6] * wx + r[7] * wy + r[8] * wz);
      for (let k = 0; k < direct.length; ++k) worst = Math.max(worst, Math.abs(rotated[k] - direct[k]));
    }
    return worst;
  }

  // --- camera (examples/render/camera.hpp, the same float roundings) ------------------------------

  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const len3 = (a) => Math.sqrt(dot(a, a));
  const unit = (a) => mul(a, 1 / len3(a));
  const f32 = Math.fround;

  function basis(c) {
    const forward = unit(sub(c.target, c.eye));
    const right = unit(cross(forward, c.up));
    return { right, up: cross(right, forward), forward };
  }

  function halfTangents(c, aspect) {
    const t = Math.tan(c.fov * Math.PI / 360);
    return c.fovHorizontal ? [t, t / aspect] : [t * aspect, t];
  }

  function viewMatrix(c) {
    const { right: r, up: u, forward: f } = basis(c);
    const m = new Array(16).fill(0);
    m[0] = f32(r[0]), m[4] = f32(r[1]), m[8] = f32(r[2]), m[12] = f32(-dot(r, c.eye));
    m[1] = f32(u[0]), m[5] = f32(u[1]), m[9] = f32(u[2]), m[13] = f32(-dot(u, c.eye));
    m[2] = f32(-f[0]), m[6] = f32(-f[1]), m[10] = f32(-f[2]), m[14] = f32(dot(f, c.eye));
    m[15] = 1;
    return m;
  }

  function projectionMatrix(c, aspect, near, far) {
    const [tx, ty] = halfTangents(c, aspect);
    const m = new Array(16).fill(0);
    m[0] = f32(1 / tx);
    m[5] = f32(1 / ty);
    m[10] = f32(-(far + near) / (far - near));
    m[11] = -1;
    m[14] = f32(-2 * far * near / (far - near));
    return m;
  }

  function multiply(a, b) {
    const m = new Float32Array(16);
    for (let col = 0; col < 4; ++col)
      for (let row = 0; row < 4; ++row) {
        let s = 0;
        for (let k = 0; k < 4; ++k) s += a[4 * k + row] * b[4 * col + k];
        m[4 * col + row] = s;
      }
    return m;
  }

  function clipPlanes(c, centre, radius) {
    const d = dot(sub(centre, c.eye), basis(c).forward);
    const far = Math.max(d + 1.01 * radius, 1e-3 * radius + 1e-6);
    return [Math.max(d - 1.01 * radius, far * 1e-4), far];
  }

  // An orbit about the target, as prt-view's: yaw about +y, pitch above the horizon, distance.
  function orbitFrom(c) {
    const d = sub(c.eye, c.target), distance = len3(d);
    return { yaw: Math.atan2(d[0], d[2]), pitch: Math.asin(Math.min(Math.max(d[1] / distance, -1), 1)), distance };
  }

  function orbitCamera(base, o) {
    const cp = Math.cos(o.pitch);
    const eye = add(base.target, mul([cp * Math.sin(o.yaw), Math.sin(o.pitch), cp * Math.cos(o.yaw)], o.distance));
    return { eye, target: base.target, up: [0, 1, 0], fov: base.fov, fovHorizontal: base.fovHorizontal };
  }

  // --- shaders (the GLSL of examples/render/renderer.cpp, in GLSL ES 3.00) -------------------------

  const kOutput = `
uniform float uExposure;
out vec4 fragColor;
// Linear radiance -> the exact sRGB curve.
vec4 encode(vec3 c) {
  c = clamp(c * uExposure, 0.0, 1.0);
  vec3 lo = 12.92 * c;
  vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
  return vec4(mix(lo, hi, step(vec3(0.0031308), c)), 1.0);
}
`;

  // Per vertex, two ways, as prt-render's two:
  //  - order 2 as the homework does (USE_MAT3): the int16 transport as `in mat3 aPrecomputeLT`
  //    (columns T0-2, T3-5, T6-8; one mat3 per channel for 3-channel transport), the light as
  //    `uniform mat3 uPrecomputeL[3]`, one per channel, already times the steps;
  //  - any order: the transport of vertex gl_VertexID from an R16I texture, [vertex][channel][k]
  //    in rows of uWidth; the light an RGBA32F texture of rows of 64 coefficients, times the steps.
  const kMeshVertex = `
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aScale;
#if USE_MAT3
layout(location = 2) in mat3 aPrecomputeLT;
#if CHANNELS == 3
layout(location = 5) in mat3 aPrecomputeLTG;
layout(location = 8) in mat3 aPrecomputeLTB;
#endif
uniform mat3 uPrecomputeL[3];
float dotm(mat3 a, mat3 b) { return dot(a[0], b[0]) + dot(a[1], b[1]) + dot(a[2], b[2]); }
#else
uniform highp isampler2D uTransport;
uniform highp sampler2D uLight;
uniform int uCount;  // (order+1)^2
uniform int uWidth;
float t(int i) { return float(texelFetch(uTransport, ivec2(i % uWidth, i / uWidth), 0).r); }
#endif
uniform mat4 uViewProj;
out vec3 vColor;
void main() {
  vec3 c;
#if USE_MAT3
#if CHANNELS == 3
  c = vec3(dotm(uPrecomputeL[0], aPrecomputeLT), dotm(uPrecomputeL[1], aPrecomputeLTG),
           dotm(uPrecomputeL[2], aPrecomputeLTB));
#else
  c = vec3(dotm(uPrecomputeL[0], aPrecomputeLT), dotm(uPrecomputeL[1], aPrecomputeLT),
           dotm(uPrecomputeL[2], aPrecomputeLT));
#endif
#else
  c = vec3(0.0);
  int base = gl_VertexID * CHANNELS * uCount;
  for (int k = 0; k < uCount; ++k) {
    vec3 l = texelFetch(uLight, ivec2(k % 64, k / 64), 0).rgb;
#if CHANNELS == 3
    c += l * vec3(t(base + k), t(base + uCount + k), t(base + 2 * uCount + k));
#else
    c += l * t(base + k);
#endif
  }
#endif
  vColor = aScale * c;
  gl_Position = uViewProj * vec4(aPosition, 1.0);
}
`;

  const kMeshFragment = `
in vec3 vColor;
void main() { fragColor = encode(vColor); }
`;

  // A texel bake: the transport sampled per fragment at the interpolated UV (bilinear, clamped
  // to the edge) from a 2D array texture of the int16 values, summed against the light there.
  const kTexelVertex = `
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aScale;
layout(location = 2) in vec2 aUV;
uniform mat4 uViewProj;
out vec3 vScale;
out vec2 vUV;
void main() {
  vScale = aScale;
  vUV = aUV;
  gl_Position = uViewProj * vec4(aPosition, 1.0);
}
`;

  const kTexelFragment = `
in vec3 vScale;
in vec2 vUV;
uniform highp sampler2DArray uTexels;  // channel c's coefficients 4j..4j+3 in layer c uLayers + j
uniform highp sampler2D uLight;
uniform int uCount;
uniform int uLayers;
void main() {
  vec3 c = vec3(0.0);
  for (int j = 0; j < uLayers; ++j) {
    vec4 r = texture(uTexels, vec3(vUV, float(j)));
#if CHANNELS == 3
    vec4 g = texture(uTexels, vec3(vUV, float(uLayers + j)));
    vec4 b = texture(uTexels, vec3(vUV, float(2 * uLayers + j)));
#endif
    for (int q = 0; q < 4; ++q) {
      int k = 4 * j + q;
      if (k >= uCount) break;
      vec3 l = texelFetch(uLight, ivec2(k % 64, k / 64), 0).rgb;
#if CHANNELS == 3
      c += l * vec3(r[q], g[q], b[q]);
#else
      c += l * r[q];
#endif
    }
  }
  fragColor = encode(vScale * c);
}
`;

  const kBackgroundVertex = `
out vec2 vNdc;
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  vNdc = p;
  gl_Position = vec4(p, 0.0, 1.0);
}
`;

  const kBackgroundFragment = `
in vec2 vNdc;
uniform vec3 uForward, uRight, uUp;
uniform highp sampler2D uLight;
uniform int uOrder;
vec3 L(int k) { return texelFetch(uLight, ivec2(k % 64, k / 64), 0).rgb; }
void main() {
  vec3 d = normalize(uForward + vNdc.x * uRight + vNdc.y * uUp);
  vec3 sum = vec3(0.0);
  float qmm = 0.28209479177387814;
  vec2 cs = vec2(1.0, 0.0);
  for (int m = 0; m <= uOrder; ++m) {
    if (m > 0) {
      qmm *= -sqrt(float(2 * m + 1) / float(2 * m));
      cs = vec2(cs.x * d.x - cs.y * d.y, cs.x * d.y + cs.y * d.x);
    }
    float q2 = 0.0, q1 = qmm;
    for (int l = m; l <= uOrder; ++l) {
      float q;
      if (l == m) {
        q = qmm;
      } else if (l == m + 1) {
        q = sqrt(float(2 * m + 3)) * d.z * qmm;
      } else {
        float fl = float(l), fm = float(m);
        float a = sqrt((4.0 * fl * fl - 1.0) / (fl * fl - fm * fm));
        float b = sqrt(((fl - 1.0) * (fl - 1.0) - fm * fm) / (4.0 * (fl - 1.0) * (fl - 1.0) - 1.0));
        q = a * (d.z * q1 - b * q2);
      }
      if (l > m) { q2 = q1; q1 = q; }
      int k = l * (l + 1);
      if (m == 0) sum += q * L(k);
      else sum += 1.4142135623730951 * q * (cs.x * L(k + m) + cs.y * L(k - m));
    }
  }
  fragColor = encode(sum);
}
`;

  function program(gl, header, vs, fs, name) {
    const compile = (type, src) => {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS))
        throw new Error('the ' + name + ' shader does not compile: ' + gl.getShaderInfoLog(s));
      return s;
    };
    const p = gl.createProgram();
    gl.attachShader(p, compile(gl.VERTEX_SHADER, header + vs));
    gl.attachShader(p, compile(gl.FRAGMENT_SHADER, header + kOutput + fs));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS))
      throw new Error('the ' + name + ' program does not link: ' + gl.getProgramInfoLog(p));
    return p;
  }

  // RGBA32F texture of coefficients rgb[3k + c] times step(c, k), rows of 64.
  function lightTexture(gl, tex, rgb, count, step) {
    const rows = Math.ceil(count / 64);
    const data = new Float32Array(64 * rows * 4);
    for (let k = 0; k < count; ++k)
      for (let c = 0; c < 3; ++c) data[4 * k + c] = rgb[3 * k + c] * (step ? step(c, k) : 1);
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, 64, rows, 0, gl.RGBA, gl.FLOAT, data);
  }

  function nearestTexture(gl) {
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    return tex;
  }

  // --- the page -----------------------------------------------------------------------------------

  function main() {
    if (new Uint8Array(new Uint16Array([1]).buffer)[0] !== 1) throw new Error('this machine is big-endian: the data are little-endian');
    const data = JSON.parse(document.getElementById('prt-data').textContent);
    const P = params();
    if (P.get('ui') === '0') document.getElementById('prt-panel').style.display = 'none';

    const canvas = document.getElementById('prt-canvas');
    const dpr = window.devicePixelRatio || 1;
    canvas.style.width = data.width + 'px';
    canvas.style.height = data.height + 'px';
    canvas.width = Math.round(data.width * dpr);
    canvas.height = Math.round(data.height * dpr);
    const antialias = P.has('aa') ? P.get('aa') !== '0' : data.antialias;
    const gl = canvas.getContext('webgl2', { antialias, depth: true, alpha: false, preserveDrawingBuffer: true });
    if (!gl) throw new Error('this browser gives no WebGL2 context');

    const positions = new Float32Array(bytes(data.positions));
    const indexed = data.indexType !== 'none';
    const indices = !indexed ? null : data.indexType === 'uint16' ? new Uint16Array(bytes(data.indices)) : new Uint32Array(bytes(data.indices));
    const uv = indexed ? null : new Float32Array(bytes(data.uv));
    const whole = positions.length === 3 * data.vertices &&
      (indexed ? indices.length === 3 * data.triangles : uv.length === 2 * data.vertices && data.vertices === 3 * data.triangles);
    if (!whole) throw new Error('the embedded mesh is truncated');
    const centre = mul(add(data.lo, data.hi), 0.5);
    const radius = Math.max(0.5 * len3(sub(data.hi, data.lo)), 1e-6);

    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const posBuf = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, posBuf);
    gl.bufferData(gl.ARRAY_BUFFER, positions, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    if (indexed) {
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gl.createBuffer());
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
    } else {
      gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
      gl.bufferData(gl.ARRAY_BUFFER, uv, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(2);
      gl.vertexAttribPointer(2, 2, gl.FLOAT, false, 0, 0);
    }
    const scaleBuf = gl.createBuffer();
    gl.bindVertexArray(null);

    const maxSize = gl.getParameter(gl.MAX_TEXTURE_SIZE);
    // Bilinear filtering of 32-bit floats needs OES_texture_float_linear; without it the texel
    // values go into half floats (11 bits: the int16's lower bits are lost).
    const floatLinear = !!gl.getExtension('OES_texture_float_linear');
    const header = (channels, mat3) => '#version 300 es\nprecision highp float;\nprecision highp int;\n#define CHANNELS ' +
      channels + '\n#define USE_MAT3 ' + (mat3 ? 1 : 0) + '\n';
    const forceBuffer = P.get('path') === 'buffer';  // as prt-render --buffer
    const modes = data.modes.map((m) => {
      const n = (m.order + 1) * (m.order + 1);
      const q = new Int16Array(bytes(m.transport));
      const common = {
        name: m.name, order: m.order, channels: m.channels, count: n, steps: m.steps, scale: m.scale,
        scaleArray: m.scaleArray ? new Float32Array(bytes(m.scaleArray)) : null, light: nearestTexture(gl),
        quantisation: m.quantisation,
      };
      if (m.texels) {
        const { width, height, layers } = m.texels;
        const depth = m.channels * layers;
        if (q.length !== width * height * 4 * depth) throw new Error('mode ' + m.name + ': the embedded texel transport is truncated');
        if (width > maxSize || height > maxSize || depth > gl.getParameter(gl.MAX_ARRAY_TEXTURE_LAYERS))
          throw new Error('mode ' + m.name + ': the texel transport (' + width + ' x ' + height + ', ' + depth + ' layers) exceeds this WebGL\'s textures');
        const tex = gl.createTexture();
        gl.bindTexture(gl.TEXTURE_2D_ARRAY, tex);
        gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
        gl.texImage3D(gl.TEXTURE_2D_ARRAY, 0, floatLinear ? gl.RGBA32F : gl.RGBA16F, width, height, depth, 0, gl.RGBA, gl.FLOAT, Float32Array.from(q));
        // No mipmaps; bilinear, clamped so that charts at the atlas border take no other side.
        gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
        gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
        gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
        gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
        gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAX_LEVEL, 0);
        return Object.assign(common, { texels: true, layers, tex, program: program(gl, header(m.channels, false), kTexelVertex, kTexelFragment, 'texel') });
      }
      if (m.order === 2 && !forceBuffer) {
        const buffer = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
        gl.bufferData(gl.ARRAY_BUFFER, q, gl.STATIC_DRAW);
        return Object.assign(common, { texels: false, mat3: true, buffer, program: program(gl, header(m.channels, true), kMeshVertex, kMeshFragment, 'mesh') });
      }
      if (q.length !== data.vertices * m.channels * n) throw new Error('mode ' + m.name + ': the embedded transport is truncated');
      const width = Math.min(q.length, maxSize);
      const height = Math.ceil(q.length / width);
      if (height > maxSize) throw new Error('mode ' + m.name + ': ' + q.length + ' transport values exceed this WebGL\'s ' + maxSize + ' x ' + maxSize + ' texture');
      const padded = new Int16Array(width * height);
      padded.set(q);
      const tex = nearestTexture(gl);
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.R16I, width, height, 0, gl.RED_INTEGER, gl.SHORT, padded);
      return Object.assign(common, { texels: false, mat3: false, width, tex, program: program(gl, header(m.channels, false), kMeshVertex, kMeshFragment, 'mesh') });
    });
    const bgProgram = program(gl, '#version 300 es\nprecision highp float;\nprecision highp int;\n', kBackgroundVertex, kBackgroundFragment, 'background');
    const bgLight = nearestTexture(gl);
    const emptyVao = gl.createVertexArray();
    const lightCount = (data.lightOrder + 1) * (data.lightOrder + 1);

    const state = {
      mode: 0,
      angle: P.has('rotate') ? Number(P.get('rotate')) : data.rotate,
      exposure: P.has('exposure') ? Number(P.get('exposure')) : data.exposure,
      background: P.has('background') ? P.get('background') !== '0' : data.background,
      orbit: orbitFrom(data.camera),
      exact: true,  // prt-render's camera itself until the view is moved
      animate: false,
      lightDirty: true,
    };
    if (P.has('mode')) {
      const want = P.get('mode');
      const i = modes.findIndex((m) => m.name === want);
      state.mode = i >= 0 ? i : Number(want);
      if (!(state.mode >= 0 && state.mode < modes.length)) throw new Error('no mode ' + want + ' (the page has ' + modes.map((m) => m.name).join(', ') + ')');
    }
    for (const k of ['angle', 'exposure']) if (!Number.isFinite(state[k])) throw new Error('the URL\'s ' + k + ' is not a number');
    const initial = { angle: state.angle, exposure: state.exposure, background: state.background, orbit: { ...state.orbit } };
    let uploadedMode = -1;

    function uploadLight() {
      const r = rotationAxisAngle(0, 1, 0, state.angle);
      const light = state.angle === 0 ? data.light : shRotate(data.lightOrder, 3, r, data.light);
      const m = modes[state.mode];
      const step = (c, k) => m.steps[(m.channels === 3 ? c : 0) * m.count + k];
      if (m.mat3) {
        const u = new Float32Array(27);  // uPrecomputeL[c], column-major: column j holds L_{3j..3j+2}
        for (let c = 0; c < 3; ++c)
          for (let k = 0; k < 9; ++k) u[9 * c + k] = light[3 * k + c] * step(c, k);
        gl.useProgram(m.program);
        gl.uniformMatrix3fv(gl.getUniformLocation(m.program, 'uPrecomputeL'), false, u);
      } else lightTexture(gl, m.light, light, m.count, step);
      lightTexture(gl, bgLight, light, lightCount, null);
      state.lightDirty = false;
    }

    // The mode's attributes: its scale, and on the mat3 path its transport (9 int16 a channel
    // per vertex, each mat3 three locations, one per column).
    function bindMode(m) {
      gl.bindVertexArray(vao);
      if (!m.texels)
        for (let loc = 2; loc < 11; ++loc) gl.disableVertexAttribArray(loc);
      if (m.mat3) {
        gl.bindBuffer(gl.ARRAY_BUFFER, m.buffer);
        for (let c = 0; c < m.channels; ++c)
          for (let col = 0; col < 3; ++col) {
            const loc = 2 + 3 * c + col;
            gl.enableVertexAttribArray(loc);
            gl.vertexAttribPointer(loc, 3, gl.SHORT, false, 18 * m.channels, 2 * (9 * c + 3 * col));
          }
      }
      if (m.scaleArray) {
        gl.bindBuffer(gl.ARRAY_BUFFER, scaleBuf);
        gl.bufferData(gl.ARRAY_BUFFER, m.scaleArray, gl.STATIC_DRAW);
        gl.enableVertexAttribArray(1);
        gl.vertexAttribPointer(1, 3, gl.FLOAT, false, 0, 0);
      } else {
        gl.disableVertexAttribArray(1);
        gl.vertexAttrib3f(1, m.scale[0], m.scale[1], m.scale[2]);
      }
      gl.bindVertexArray(null);
    }

    function draw() {
      const m = modes[state.mode];
      if (uploadedMode !== state.mode) { bindMode(m); uploadedMode = state.mode; state.lightDirty = true; }
      if (state.lightDirty) uploadLight();
      const camera = state.exact ? data.camera : orbitCamera(data.camera, state.orbit);
      const w = canvas.width, h = canvas.height, aspect = w / h;
      const exposure = Math.pow(2, state.exposure);
      gl.viewport(0, 0, w, h);
      gl.clearColor(0, 0, 0, 1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      if (state.background) {
        const b = basis(camera), [tx, ty] = halfTangents(camera, aspect);
        gl.useProgram(bgProgram);
        gl.uniform3f(gl.getUniformLocation(bgProgram, 'uForward'), b.forward[0], b.forward[1], b.forward[2]);
        gl.uniform3f(gl.getUniformLocation(bgProgram, 'uRight'), b.right[0] * tx, b.right[1] * tx, b.right[2] * tx);
        gl.uniform3f(gl.getUniformLocation(bgProgram, 'uUp'), b.up[0] * ty, b.up[1] * ty, b.up[2] * ty);
        gl.uniform1i(gl.getUniformLocation(bgProgram, 'uOrder'), data.lightOrder);
        gl.uniform1f(gl.getUniformLocation(bgProgram, 'uExposure'), exposure);
        gl.activeTexture(gl.TEXTURE1);
        gl.bindTexture(gl.TEXTURE_2D, bgLight);
        gl.uniform1i(gl.getUniformLocation(bgProgram, 'uLight'), 1);
        gl.disable(gl.DEPTH_TEST);
        gl.depthMask(false);
        gl.bindVertexArray(emptyVao);
        gl.drawArrays(gl.TRIANGLES, 0, 3);
        gl.depthMask(true);
      }
      const [near, far] = clipPlanes(camera, centre, radius);
      const vp = multiply(projectionMatrix(camera, aspect, near, far), viewMatrix(camera));
      gl.useProgram(m.program);
      gl.uniformMatrix4fv(gl.getUniformLocation(m.program, 'uViewProj'), false, vp);
      gl.uniform1f(gl.getUniformLocation(m.program, 'uExposure'), exposure);
      if (!m.mat3) {  // (the mat3 path has its transport in attributes, its light in uPrecomputeL)
        gl.uniform1i(gl.getUniformLocation(m.program, 'uCount'), m.count);
        gl.activeTexture(gl.TEXTURE0);
        if (m.texels) {
          gl.bindTexture(gl.TEXTURE_2D_ARRAY, m.tex);
          gl.uniform1i(gl.getUniformLocation(m.program, 'uTexels'), 0);
          gl.uniform1i(gl.getUniformLocation(m.program, 'uLayers'), m.layers);
        } else {
          gl.bindTexture(gl.TEXTURE_2D, m.tex);
          gl.uniform1i(gl.getUniformLocation(m.program, 'uTransport'), 0);
          gl.uniform1i(gl.getUniformLocation(m.program, 'uWidth'), m.width);
        }
        gl.activeTexture(gl.TEXTURE1);
        gl.bindTexture(gl.TEXTURE_2D, m.light);
        gl.uniform1i(gl.getUniformLocation(m.program, 'uLight'), 1);
      }
      gl.enable(gl.DEPTH_TEST);
      gl.depthFunc(gl.LESS);
      gl.bindVertexArray(vao);
      if (indexed) gl.drawElements(gl.TRIANGLES, indices.length, data.indexType === 'uint16' ? gl.UNSIGNED_SHORT : gl.UNSIGNED_INT, 0);
      else gl.drawArrays(gl.TRIANGLES, 0, data.vertices);
      gl.bindVertexArray(null);
      const err = gl.getError();
      if (err !== gl.NO_ERROR) throw new Error('WebGL error 0x' + err.toString(16) + ' while drawing');
      showState();
    }

    // --- the panel and the input ------------------------------------------------------------------

    const $ = (id) => document.getElementById(id);
    const modeSelect = $('prt-mode'), angleSlider = $('prt-angle'), exposureSlider = $('prt-exposure'), bgBox = $('prt-background');
    modes.forEach((m, i) => {
      const o = document.createElement('option');
      o.value = String(i);
      o.textContent = m.name + ' (order ' + m.order + ', ' + m.channels + ' channel' + (m.channels > 1 ? 's' : '') + ')';
      modeSelect.appendChild(o);
    });
    $('prt-mode-row').style.display = modes.length > 1 ? '' : 'none';
    function showState() {
      const m = modes[state.mode];
      modeSelect.value = String(state.mode);
      angleSlider.value = String(((state.angle % 360) + 360) % 360);
      exposureSlider.value = String(state.exposure);
      bgBox.checked = state.background;
      $('prt-angle-value').textContent = state.angle.toFixed(0) + '\u00b0';
      $('prt-exposure-value').textContent = (state.exposure >= 0 ? '+' : '') + state.exposure.toFixed(2) + ' EV';
      $('prt-info').textContent = data.vertices + ' vertices, ' + data.triangles + ' triangles; ' + m.name + ': order ' + m.order +
        ', ' + m.channels + ' channel' + (m.channels > 1 ? 's' : '') + (m.texels ? ' per texel' : m.mat3 ? ' as mat3 attributes' : '') + ', int16 transport (max ' + m.quantisation.maxCodes.toFixed(3) +
        ' codes off the float sum at the file\'s light and exposure)';
    }
    let pending = false;
    function redraw() {
      if (pending) return;
      pending = true;
      requestAnimationFrame(frame);
    }
    let last = 0;
    function frame(now) {
      pending = false;
      if (state.animate) {
        if (last) state.angle = (state.angle + 45 * (now - last) / 1000) % 360;
        last = now;
        state.lightDirty = true;
        redraw();
      } else last = 0;
      try { draw(); } catch (e) { fail(e.message); }
    }
    const turn = (deg) => { state.angle = (state.angle + deg) % 360; state.lightDirty = true; redraw(); };
    modeSelect.addEventListener('change', () => { state.mode = Number(modeSelect.value); redraw(); });
    angleSlider.addEventListener('input', () => { state.angle = Number(angleSlider.value); state.lightDirty = true; redraw(); });
    exposureSlider.addEventListener('input', () => { state.exposure = Number(exposureSlider.value); redraw(); });
    bgBox.addEventListener('change', () => { state.background = bgBox.checked; redraw(); });
    $('prt-reset').addEventListener('click', reset);
    function reset() {
      Object.assign(state, { angle: initial.angle, exposure: initial.exposure, background: initial.background,
                             orbit: { ...initial.orbit }, exact: true, animate: false, lightDirty: true });
      redraw();
    }
    window.addEventListener('keydown', (e) => {
      // The panel's own controls keep their keys (a focused slider's arrows move the slider).
      if (e.target && (e.target.tagName === 'SELECT' || e.target.tagName === 'INPUT' || e.target.tagName === 'BUTTON')) return;
      switch (e.key) {
        case 'ArrowLeft': turn(-5); break;
        case 'ArrowRight': turn(5); break;
        case 'ArrowUp': state.orbit.pitch = Math.min(state.orbit.pitch + 0.05, 1.55); state.exact = false; redraw(); break;
        case 'ArrowDown': state.orbit.pitch = Math.max(state.orbit.pitch - 0.05, -1.55); state.exact = false; redraw(); break;
        case 'b': case 'B': state.background = !state.background; redraw(); break;
        case '+': case '=': state.exposure += 0.5; redraw(); break;
        case '-': state.exposure -= 0.5; redraw(); break;
        case ' ': state.animate = !state.animate; redraw(); break;
        case 'm': case 'M': state.mode = (state.mode + 1) % modes.length; redraw(); break;
        case 'r': case 'R': reset(); break;
        default:
          if (e.key >= '1' && e.key <= '9' && Number(e.key) <= modes.length) { state.mode = Number(e.key) - 1; redraw(); break; }
          return;
      }
      e.preventDefault();
    });
    // Left drag orbits; right drag (or shift + drag) turns the environment; the wheel zooms.
    let drag = null;
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
    canvas.addEventListener('pointerdown', (e) => {
      drag = { x: e.clientX, y: e.clientY, env: e.button === 2 || e.shiftKey };
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener('pointerup', () => { drag = null; });
    canvas.addEventListener('pointercancel', () => { drag = null; });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX, drag.y = e.clientY;
      if (drag.env) turn(dx * 0.5);
      else {
        state.orbit.yaw -= dx * 0.01;
        state.orbit.pitch = Math.min(Math.max(state.orbit.pitch + dy * 0.01, -1.55), 1.55);
        state.exact = false;
        redraw();
      }
    });
    canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      state.orbit.distance *= Math.pow(0.9, -Math.sign(e.deltaY));
      state.exact = false;
      redraw();
    }, { passive: false });

    // The first frame, drawn before the page has loaded: a headless screenshot taken at the load
    // event sees it.
    draw();
    gl.finish();
    if (P.get('selftest') === '1') {
      for (const order of [1, 2, 4, 8, 16]) console.log('prt-webgl: selftest order ' + order + ': max |M Y(w) - Y(R w)| = ' + selfTest(order).toExponential(2));
    }
    if (failed) return;
    root.dataset.prtState = 'drawn';
    document.title += ' [drawn]';
    console.log('prt-webgl: first frame drawn');
  }

  try { main(); } catch (e) { fail(e.message); }
})();
