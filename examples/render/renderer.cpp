#include "renderer.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "prt.h"

namespace prt_render {

namespace {

const char* kMeshVertex = R"(
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aScale;
#if USE_MAT3
// The homework's layout: columns T0-2, T3-5, T6-8 of each channel's transport.
layout(location = 2) in mat3 aPrecomputeLT;
#if CHANNELS == 3
layout(location = 5) in mat3 aPrecomputeLTG;
layout(location = 8) in mat3 aPrecomputeLTB;
#endif
uniform mat3 uPrecomputeL[3];  // the light, one mat3 per channel (R, G, B)
float dotm(mat3 a, mat3 b) { return dot(a[0], b[0]) + dot(a[1], b[1]) + dot(a[2], b[2]); }
#else
layout(location = 2) in uint aRow;
uniform samplerBuffer uTransport;  // R32F: [row][channel][k]
uniform samplerBuffer uLight;      // RGBA32F: coefficient k = (r, g, b, 0)
uniform int uCount;                // (order+1)^2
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
  int base = int(aRow) * CHANNELS * uCount;
  for (int k = 0; k < uCount; ++k) {
    vec3 l = texelFetch(uLight, k).rgb;
#if CHANNELS == 3
    c += l * vec3(texelFetch(uTransport, base + k).r, texelFetch(uTransport, base + uCount + k).r,
                  texelFetch(uTransport, base + 2 * uCount + k).r);
#else
    c += l * texelFetch(uTransport, base + k).r;
#endif
  }
#endif
  vColor = aScale * c;
  gl_Position = uViewProj * vec4(aPosition, 1.0);
}
)";

// A texel bake: the transport sampled per fragment at the interpolated UV (bilinear, clamp to
// edge) from a 2D array texture, and summed against the light there.
const char* kTexelVertex = R"(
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
)";

const char* kTexelFragment = R"(
in vec3 vScale;
in vec2 vUV;
uniform sampler2DArray uTexels;  // RGBA32F: channel c's coefficients 4j..4j+3 in layer c uLayers + j
uniform samplerBuffer uLight;    // RGBA32F: coefficient k = (r, g, b, 0)
uniform int uCount;              // (order+1)^2
uniform int uLayers;             // layers per channel, ceil(uCount / 4)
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
      vec3 l = texelFetch(uLight, k).rgb;
#if CHANNELS == 3
      c += l * vec3(r[q], g[q], b[q]);
#else
      c += l * r[q];
#endif
    }
  }
  fragColor = encode(vScale * c);
}
)";

const char* kOutput = R"(
uniform float uExposure;
uniform int uEncode;
out vec4 fragColor;
// Linear radiance -> what the framebuffer gets: unchanged, or the exact sRGB curve.
vec4 encode(vec3 c) {
  c *= uExposure;
  if (uEncode == 0) return vec4(c, 1.0);
  c = clamp(c, 0.0, 1.0);
  vec3 lo = 12.92 * c;
  vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
  return vec4(mix(lo, hi, step(vec3(0.0031308), c)), 1.0);
}
)";

// set_corner_colours: the colour of each corner as it is (in the scale attribute's place).
const char* kColourVertex = R"(
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aScale;
uniform mat4 uViewProj;
out vec3 vColor;
void main() {
  vColor = aScale;
  gl_Position = uViewProj * vec4(aPosition, 1.0);
}
)";

const char* kMeshFragment = R"(
in vec3 vColor;
void main() { fragColor = encode(vColor); }
)";

const char* kBackgroundVertex = R"(
out vec2 vNdc;
void main() {
  // One triangle covering the screen.
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  vNdc = p;
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

// sum_k L_k Y_k(d): the real SH with the Condon-Shortley phase (docs/conventions.md section 1)
// by the normalised recurrence Q(l,m) (the associated Legendre function times its
// normalisation, without its sin^m factor) times Re/Im (x + i y)^m.
const char* kBackgroundFragment = R"(
in vec2 vNdc;
uniform vec3 uForward, uRight, uUp;  // right and up scaled by the half-angle tangents
uniform samplerBuffer uLight;
uniform int uOrder;
void main() {
  vec3 d = normalize(uForward + vNdc.x * uRight + vNdc.y * uUp);
  vec3 sum = vec3(0.0);
  float qmm = 0.28209479177387814;  // Q(0,0) = 1/sqrt(4 pi)
  vec2 cs = vec2(1.0, 0.0);          // (x + i y)^m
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
      if (m == 0) {
        sum += q * texelFetch(uLight, k).rgb;
      } else {
        sum += 1.4142135623730951 * q * (cs.x * texelFetch(uLight, k + m).rgb +
                                         cs.y * texelFetch(uLight, k - m).rgb);
      }
    }
  }
  fragColor = encode(sum);
}
)";

// A compile or link failure with the driver's log on one line: the tools print one error line.
std::runtime_error gl_failure(const char* name, const char* what, const char* log) {
  std::string msg = std::string("the ") + name + what + log;
  for (char& c : msg)
    if (c == '\n') c = ' ';
  return std::runtime_error(msg);
}

GLuint compile(GLenum type, const std::string& src, const char* name) {
  GLuint s = gl.CreateShader(type);
  const char* p = src.c_str();
  gl.ShaderSource(s, 1, &p, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    gl.DeleteShader(s);
    throw gl_failure(name, " shader does not compile: ", log);
  }
  return s;
}

GLuint link(const std::string& header, const char* vs, const char* fs, const char* name) {
  const std::string v = header + vs;
  const std::string f = header + kOutput + fs;
  GLuint a = compile(GL_VERTEX_SHADER, v, name);
  GLuint b = compile(GL_FRAGMENT_SHADER, f, name);
  GLuint p = gl.CreateProgram();
  gl.AttachShader(p, a);
  gl.AttachShader(p, b);
  gl.LinkProgram(p);
  gl.DeleteShader(a);
  gl.DeleteShader(b);
  GLint ok = 0;
  gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
    gl.DeleteProgram(p);
    throw gl_failure(name, " program does not link: ", log);
  }
  return p;
}

}  // namespace

Renderer::Renderer(const Bake& bake, bool force_buffer) : bake_(bake) {
  mat3_ = bake.order == 2 && !force_buffer && !bake.texels;
  const std::string header = "#version 330 core\n#define USE_MAT3 " + std::to_string(mat3_ ? 1 : 0) +
                             "\n#define CHANNELS " + std::to_string(bake.channels) + "\n";
  mesh_program_ = bake.texels ? link(header, kTexelVertex, kTexelFragment, "texel")
                              : link(header, kMeshVertex, kMeshFragment, "mesh");
  bg_program_ = link(header, kBackgroundVertex, kBackgroundFragment, "background");
  colour_program_ = link(header, kColourVertex, kMeshFragment, "false-colour");

  gl.GenVertexArrays(1, &vao_);
  gl.GenVertexArrays(1, &empty_vao_);
  gl.GenBuffers(4, buffers_);
  gl.BindVertexArray(vao_);
  const size_t corners = bake.corners;
  gl.BindBuffer(GL_ARRAY_BUFFER, buffers_[0]);
  gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(bake.positions.size() * sizeof(float)), bake.positions.data(), GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  gl.BindBuffer(GL_ARRAY_BUFFER, buffers_[1]);
  gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(bake.scale.size() * sizeof(float)), bake.scale.data(), GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);

  const size_t n = size_t(prt_sh_count(bake.order));
  if (bake.texels) {
    gl.BindBuffer(GL_ARRAY_BUFFER, buffers_[2]);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(bake.uv.size() * sizeof(float)), bake.uv.data(), GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    GLint max_size = 0, max_layers = 0;
    gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
    gl.GetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
    const int layers = bake.channels * bake.texel_layers;
    if (bake.texel_width > max_size || bake.texel_height > max_size)
      throw std::runtime_error("the texel transport's " + std::to_string(bake.texel_width) + " x " +
                               std::to_string(bake.texel_height) + " texels exceed this OpenGL's texture limit of " +
                               std::to_string(max_size));
    if (layers > max_layers)
      throw std::runtime_error("the texel transport needs " + std::to_string(layers) +
                               " RGBA texture layers, more than this OpenGL's limit of " + std::to_string(max_layers) +
                               " (use a lower --order)");
    gl.GenTextures(1, &texels_tex_);
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, texels_tex_);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGBA32F, bake.texel_width, bake.texel_height, layers, 0, GL_RGBA,
                  GL_FLOAT, bake.texel_table.data());
    // No mipmaps (the default minification filter would leave the texture incomplete: black);
    // bilinear, and clamped so that the chart edges at the atlas border take no other side.
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, 0);
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, 0);
  } else if (mat3_) {
    // Per corner: channels x 9 floats; each mat3 takes three locations, one per column.
    const size_t per = size_t(bake.channels) * 9;
    std::vector<float> attrs(corners * per);
    for (size_t i = 0; i < corners; ++i)
      std::memcpy(&attrs[i * per], &bake.transport[size_t(bake.row[i]) * per], per * sizeof(float));
    gl.BindBuffer(GL_ARRAY_BUFFER, buffers_[2]);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(attrs.size() * sizeof(float)), attrs.data(), GL_STATIC_DRAW);
    for (int c = 0; c < bake.channels; ++c)
      for (int col = 0; col < 3; ++col) {
        const GLuint loc = GLuint(2 + 3 * c + col);
        gl.EnableVertexAttribArray(loc);
        gl.VertexAttribPointer(loc, 3, GL_FLOAT, GL_FALSE, GLsizei(per * sizeof(float)),
                               reinterpret_cast<const void*>((size_t(c) * 9 + 3 * col) * sizeof(float)));
      }
  } else {
    gl.BindBuffer(GL_ARRAY_BUFFER, buffers_[2]);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(bake.row.size() * sizeof(uint32_t)), bake.row.data(), GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribIPointer(2, 1, GL_UNSIGNED_INT, 0, nullptr);
    GLint max_texels = 0;
    gl.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
    if (double(bake.transport.size()) > double(max_texels))
      throw std::runtime_error("the transport has " + std::to_string(bake.transport.size()) +
                               " values, more than this OpenGL's buffer-texture limit of " +
                               std::to_string(max_texels) + " (use a lower --order)");
    gl.BindBuffer(GL_TEXTURE_BUFFER, buffers_[3]);
    gl.BufferData(GL_TEXTURE_BUFFER, GLsizeiptr(bake.transport.size() * sizeof(float)), bake.transport.data(), GL_STATIC_DRAW);
    gl.GenTextures(1, &transport_tex_);
    gl.BindTexture(GL_TEXTURE_BUFFER, transport_tex_);
    gl.TexBuffer(GL_TEXTURE_BUFFER, GL_R32F, buffers_[3]);
    (void)n;
  }
  gl.BindVertexArray(0);
  gl.GenBuffers(1, &light_buf_);
  gl.GenTextures(1, &light_tex_);
  check_gl("uploading the mesh");

  centre_ = (bake.lo + bake.hi) * 0.5;
  radius_ = std::max(0.5 * length(bake.hi - bake.lo), 1e-6);
  set_light(bake.light);
}

Renderer::~Renderer() {
  gl.DeleteProgram(mesh_program_);
  gl.DeleteProgram(bg_program_);
  gl.DeleteProgram(colour_program_);
  gl.DeleteVertexArrays(1, &vao_);
  gl.DeleteVertexArrays(1, &empty_vao_);
  gl.DeleteBuffers(4, buffers_);
  gl.DeleteBuffers(1, &light_buf_);
  if (transport_tex_) gl.DeleteTextures(1, &transport_tex_);
  if (texels_tex_) gl.DeleteTextures(1, &texels_tex_);
  gl.DeleteTextures(1, &light_tex_);
}

void Renderer::set_light(const std::vector<double>& rgb) {
  const size_t nl = size_t(prt_sh_count(bake_.light_order));
  if (rgb.size() != 3 * nl) throw std::runtime_error("set_light: wrong coefficient count");
  std::vector<float> texels(4 * nl);
  for (size_t k = 0; k < nl; ++k)
    for (int c = 0; c < 3; ++c) texels[4 * k + c] = float(rgb[3 * k + c]);
  gl.BindBuffer(GL_TEXTURE_BUFFER, light_buf_);
  gl.BufferData(GL_TEXTURE_BUFFER, GLsizeiptr(texels.size() * sizeof(float)), texels.data(), GL_DYNAMIC_DRAW);
  gl.BindTexture(GL_TEXTURE_BUFFER, light_tex_);
  gl.TexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, light_buf_);
  if (mat3_) {
    float m[27];  // uPrecomputeL[c], column-major: column j holds L_{3j..3j+2}
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 9; ++k) m[9 * c + k] = float(rgb[3 * size_t(k) + c]);
    gl.UseProgram(mesh_program_);
    gl.UniformMatrix3fv(gl.GetUniformLocation(mesh_program_, "uPrecomputeL"), 3, GL_FALSE, m);
    gl.UseProgram(0);
  }
  check_gl("uploading the light");
}

void Renderer::set_corner_colours(const std::vector<float>& rgb) {
  if (rgb.size() != 3 * bake_.corners) throw std::runtime_error("set_corner_colours: wrong colour count");
  gl.BindBuffer(GL_ARRAY_BUFFER, buffers_[1]);
  gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(rgb.size() * sizeof(float)), rgb.data(), GL_STATIC_DRAW);
  gl.BindBuffer(GL_ARRAY_BUFFER, 0);
  colours_ = true;
  check_gl("uploading the corner colours");
}

void Renderer::draw(const Camera& camera, int width, int height, const DrawOptions& o) {
  gl.Viewport(0, 0, width, height);
  gl.ClearColor(o.clear[0], o.clear[1], o.clear[2], 1);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const double aspect = double(width) / height;
  gl.ActiveTexture(GL_TEXTURE1);
  gl.BindTexture(GL_TEXTURE_BUFFER, light_tex_);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_BUFFER, transport_tex_);
  gl.BindTexture(GL_TEXTURE_2D_ARRAY, texels_tex_);

  if (o.background) {
    const Basis b = camera_basis(camera);
    double tx, ty;
    half_tangents(camera, aspect, &tx, &ty);
    gl.UseProgram(bg_program_);
    gl.Uniform3f(gl.GetUniformLocation(bg_program_, "uForward"), float(b.forward.x), float(b.forward.y), float(b.forward.z));
    gl.Uniform3f(gl.GetUniformLocation(bg_program_, "uRight"), float(b.right.x * tx), float(b.right.y * tx), float(b.right.z * tx));
    gl.Uniform3f(gl.GetUniformLocation(bg_program_, "uUp"), float(b.up.x * ty), float(b.up.y * ty), float(b.up.z * ty));
    gl.Uniform1i(gl.GetUniformLocation(bg_program_, "uLight"), 1);
    gl.Uniform1i(gl.GetUniformLocation(bg_program_, "uOrder"), bake_.light_order);
    gl.Uniform1f(gl.GetUniformLocation(bg_program_, "uExposure"), o.exposure);
    gl.Uniform1i(gl.GetUniformLocation(bg_program_, "uEncode"), o.encode_srgb ? 1 : 0);
    gl.Disable(GL_DEPTH_TEST);
    gl.DepthMask(GL_FALSE);
    gl.BindVertexArray(empty_vao_);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.DepthMask(GL_TRUE);
  }

  double znear, zfar;
  clip_planes(camera, centre_, radius_, &znear, &zfar);
  const Mat4 vp = multiply(projection_matrix(camera, aspect, znear, zfar), view_matrix(camera));
  const GLuint program = colours_ ? colour_program_ : mesh_program_;
  gl.UseProgram(program);
  gl.UniformMatrix4fv(gl.GetUniformLocation(program, "uViewProj"), 1, GL_FALSE, vp.data());
  gl.Uniform1f(gl.GetUniformLocation(program, "uExposure"), o.exposure);
  gl.Uniform1i(gl.GetUniformLocation(program, "uEncode"), o.encode_srgb ? 1 : 0);
  if (bake_.texels && !colours_) {
    gl.Uniform1i(gl.GetUniformLocation(mesh_program_, "uTexels"), 0);
    gl.Uniform1i(gl.GetUniformLocation(mesh_program_, "uLight"), 1);
    gl.Uniform1i(gl.GetUniformLocation(mesh_program_, "uCount"), prt_sh_count(bake_.order));
    gl.Uniform1i(gl.GetUniformLocation(mesh_program_, "uLayers"), bake_.texel_layers);
  } else if (!mat3_ && !colours_) {
    gl.Uniform1i(gl.GetUniformLocation(mesh_program_, "uTransport"), 0);
    gl.Uniform1i(gl.GetUniformLocation(mesh_program_, "uLight"), 1);
    gl.Uniform1i(gl.GetUniformLocation(mesh_program_, "uCount"), prt_sh_count(bake_.order));
  }
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.BindVertexArray(vao_);
  gl.DrawArrays(GL_TRIANGLES, 0, GLsizei(bake_.corners));
  gl.BindVertexArray(0);
  gl.UseProgram(0);
  check_gl("drawing");
}

OffscreenTarget::OffscreenTarget(int width, int height, int samples)
    : width_(width), height_(height), samples_(samples) {
  GLint max_size = 0, max_samples = 0;
  gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  if (width > max_size || height > max_size)
    throw std::runtime_error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                             " exceeds this OpenGL's limit of " + std::to_string(max_size));
  if (samples_ > max_samples) samples_ = max_samples;
  if (samples_ < 2) samples_ = 0;
  auto make = [&](GLuint* fbo, GLuint* color, GLuint* depth, int s) {
    gl.GenFramebuffers(1, fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, *fbo);
    gl.GenRenderbuffers(1, color);
    gl.BindRenderbuffer(GL_RENDERBUFFER, *color);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_RGBA32F, width, height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, *color);
    if (depth) {
      gl.GenRenderbuffers(1, depth);
      gl.BindRenderbuffer(GL_RENDERBUFFER, *depth);
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_DEPTH_COMPONENT24, width, height);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, *depth);
    }
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("the offscreen framebuffer (float RGBA, " + std::to_string(s) +
                               " samples) is not supported by this OpenGL");
  };
  make(&fbo_, &color_, &depth_, samples_);
  if (samples_ > 0) make(&resolve_fbo_, &resolve_color_, nullptr, 0);
  check_gl("creating the framebuffer");
}

OffscreenTarget::~OffscreenTarget() {
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl.DeleteFramebuffers(1, &fbo_);
  gl.DeleteRenderbuffers(1, &color_);
  gl.DeleteRenderbuffers(1, &depth_);
  if (resolve_fbo_) gl.DeleteFramebuffers(1, &resolve_fbo_);
  if (resolve_color_) gl.DeleteRenderbuffers(1, &resolve_color_);
}

void OffscreenTarget::bind() { gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_); }

std::vector<float> OffscreenTarget::read() {
  GLuint src = fbo_;
  if (samples_ > 0) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
    gl.BlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    src = resolve_fbo_;
  }
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, src);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  std::vector<float> bottom_up(size_t(width_) * height_ * 4);
  gl.ReadPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT, bottom_up.data());
  check_gl("reading the image back");
  std::vector<float> out(bottom_up.size());
  const size_t row = size_t(width_) * 4;
  for (int y = 0; y < height_; ++y)
    std::memcpy(&out[size_t(y) * row], &bottom_up[size_t(height_ - 1 - y) * row], row * sizeof(float));
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  return out;
}

}  // namespace prt_render
