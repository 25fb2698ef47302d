// Frame read-back and encoding benchmarks, on a realistic shaded frame drawn in GL: a ray-traced
// sphere with Blinn-Phong shading, gradient-noise detail at two scales, a fine stripe pattern and
// a gradient background, sRGB-encoded (display-referred, as the renderer hands frames over).
//
//   Readback/Sync       OffscreenTarget::readRgba8 (glReadPixels into client memory), per frame.
//   Readback/PboIssue   ReadbackPool::begin alone: resolve, glReadPixels into a PBO, fence.
//   Readback/PboFinish  ReadbackPool::finish after the copy has completed: map, flip, unmap.
//   Readback/PboFrame   begin this frame + finish the previous one (the steady pipelined cost).
//                       error: bytes that differ from the synchronous read (must be 0).
//   Encode/<format>     encodeImage of the frame: bytes out, and the error: PSNR in dB against
//                       the source for JPEG; max |diff| after decoding (8-bit levels) otherwise.
// Each at 1280x720 and 1920x1080. Target (issue 5): JPEG of a 720p frame under 4 ms.
//
//   build/release/tests/bench/bench_render_io [--benchmark_filter=Encode]
#include "dextwin/render/egl_context.h"
#include "dextwin/render/frame_encode.h"
#include "dextwin/render/offscreen_target.h"
#include "dextwin/render/readback_pool.h"
#include "image_compare.h"
#include "shader_compile.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

constexpr const char* kVertex = R"(#version 430 core
const vec2 corners[3] = vec2[3](vec2(-1.0, -1.0), vec2(3.0, -1.0), vec2(-1.0, 3.0));
void main() { gl_Position = vec4(corners[gl_VertexID], 0.0, 1.0); }
)";

constexpr const char* kFragment = R"(#version 430 core
uniform vec2 u_size_px;
out vec4 colour;

float hash(vec3 p) {
  p = fract(p * 0.3183099 + 0.1);
  p *= 17.0;
  return fract(p.x * p.y * p.z * (p.x + p.y + p.z));
}
float noise(vec3 x) {  // value noise, smooth
  vec3 i = floor(x);
  vec3 f = fract(x);
  f = f * f * (3.0 - 2.0 * f);
  return mix(mix(mix(hash(i), hash(i + vec3(1, 0, 0)), f.x),
                 mix(hash(i + vec3(0, 1, 0)), hash(i + vec3(1, 1, 0)), f.x), f.y),
             mix(mix(hash(i + vec3(0, 0, 1)), hash(i + vec3(1, 0, 1)), f.x),
                 mix(hash(i + vec3(0, 1, 1)), hash(i + vec3(1, 1, 1)), f.x), f.y), f.z);
}
vec3 toSrgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
void main() {
  vec2 uv = (gl_FragCoord.xy - 0.5 * u_size_px) / u_size_px.y;
  vec3 ro = vec3(0.0, 0.0, 3.0);
  vec3 rd = normalize(vec3(uv, -1.6));
  vec3 bg = mix(vec3(0.08, 0.09, 0.12), vec3(0.35, 0.4, 0.5), gl_FragCoord.y / u_size_px.y);
  float b = dot(ro, rd);
  float disc = b * b - dot(ro, ro) + 1.0;
  vec3 c = bg;
  if (disc > 0.0) {
    float t = -b - sqrt(disc);
    vec3 p = ro + t * rd;
    float detail = 0.6 * noise(p * 6.0) + 0.3 * noise(p * 40.0) + 0.1 * noise(p * 160.0);
    vec3 n = normalize(p + 0.08 * vec3(noise(p * 40.0 + 3.0), noise(p * 40.0 + 7.0),
                                       noise(p * 40.0 + 11.0)) - 0.04);
    vec3 l = normalize(vec3(0.6, 0.7, 0.5));
    vec3 h = normalize(l - rd);
    float stripes = 0.5 + 0.5 * sin(p.y * 220.0);  // a turned surface's feed marks
    vec3 albedo = mix(vec3(0.55, 0.56, 0.6), vec3(0.75, 0.72, 0.68), detail) * (0.85 + 0.15 * stripes);
    c = albedo * (0.08 + max(dot(n, l), 0.0)) + vec3(0.9) * pow(max(dot(n, h), 0.0), 60.0);
  }
  colour = vec4(toSrgb(c), 1.0);
}
)";

struct Scene {
  int width_px;
  int height_px;
  std::optional<OffscreenTarget> target;
  Frame rgba8;       // the shaded frame, read synchronously: the encoders' source
  Frame rgba_float;  // the same as floats (c / 255), for PNG16 and EXR
};

bool drawScene(Scene& s, const Program& program, const VertexArray& vao) {
  Result<OffscreenTarget> target = OffscreenTarget::create({s.width_px, s.height_px, 1});
  if (!target) {
    std::fprintf(stderr, "%s\n", target.error().message.c_str());
    return false;
  }
  s.target.emplace(std::move(target).value());
  s.target->bindForDrawing();
  glUseProgram(program.get());
  glUniform2f(glGetUniformLocation(program.get(), "u_size_px"), static_cast<float>(s.width_px),
              static_cast<float>(s.height_px));
  glBindVertexArray(vao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  s.rgba8 = Frame::blank(s.width_px, s.height_px, PixelType::Rgba8);
  s.target->readRgba8(s.rgba8.rgba8);
  s.rgba_float = Frame::blank(s.width_px, s.height_px, PixelType::RgbaFloat);
  s.target->readRgbaFloat(s.rgba_float.rgba_float);
  return true;
}

std::string sizeName(const Scene& s) {
  return std::to_string(s.width_px) + "x" + std::to_string(s.height_px);
}

std::size_t bytesDiffering(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  if (a.size() != b.size()) return std::max(a.size(), b.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

void registerReadback(Scene& s) {
  const std::string size = sizeName(s);
  benchmark::RegisterBenchmark(("Readback/Sync/" + size).c_str(), [&s](benchmark::State& state) {
    std::vector<std::uint8_t> pixels;
    for (auto _ : state) {
      s.target->readRgba8(pixels);
      benchmark::DoNotOptimize(pixels.data());
    }
    state.counters["error_bytes"] = static_cast<double>(bytesDiffering(pixels, s.rgba8.rgba8));
  })->Unit(benchmark::kMillisecond);

  benchmark::RegisterBenchmark(("Readback/PboIssue/" + size).c_str(), [&s](
                                                                          benchmark::State& state) {
    Result<ReadbackPool> pool = ReadbackPool::create({.buffers = 2});
    for (auto _ : state) {
      Result<ReadbackTicket> t = pool->begin(*s.target);
      state.PauseTiming();
      if (!t || !pool->finish(*t)) state.SkipWithError("readback failed");
      state.ResumeTiming();
    }
  })->Unit(benchmark::kMillisecond);

  benchmark::RegisterBenchmark(("Readback/PboFinish/" + size).c_str(), [&s](benchmark::State&
                                                                                state) {
    Result<ReadbackPool> pool = ReadbackPool::create({.buffers = 2});
    std::size_t error = 0;
    for (auto _ : state) {
      state.PauseTiming();
      Result<ReadbackTicket> t = pool->begin(*s.target);
      glFinish();  // the copy has completed, as it would have while the next frame was drawn
      state.ResumeTiming();
      if (!t) {
        state.SkipWithError(t.error().message.c_str());
        break;
      }
      Result<PooledFrame> f = pool->finish(*t);
      if (!f) {
        state.SkipWithError(f.error().message.c_str());
        break;
      }
      state.PauseTiming();
      error = bytesDiffering((*f)->rgba8, s.rgba8.rgba8);
      f = Error{"released"};
      state.ResumeTiming();
    }
    state.counters["error_bytes"] = static_cast<double>(error);
  })->Unit(benchmark::kMillisecond);

  benchmark::RegisterBenchmark(("Readback/PboFrame/" + size).c_str(), [&s](
                                                                          benchmark::State& state) {
    Result<ReadbackPool> pool = ReadbackPool::create({.buffers = 3});
    std::optional<ReadbackTicket> previous;
    PooledFrame last;
    for (auto _ : state) {
      Result<ReadbackTicket> t = pool->begin(*s.target);
      if (!t) {
        state.SkipWithError(t.error().message.c_str());
        break;
      }
      if (previous) {
        Result<PooledFrame> f = pool->finish(*previous);
        if (!f) {
          state.SkipWithError(f.error().message.c_str());
          break;
        }
        last = std::move(f).value();  // the previous last goes back to the pool here
      }
      previous = *t;
    }
    if (previous) (void)pool->finish(*previous);
    // Checked once, outside the loop: a 1080p compare costs about as much as the readback.
    state.counters["error_bytes"] =
        static_cast<double>(last ? bytesDiffering(last->rgba8, s.rgba8.rgba8) : 0);
  })->Unit(benchmark::kMillisecond);
}

void registerEncode(Scene& s, const std::string& name, const EncodeOptions& options, bool floats) {
  benchmark::RegisterBenchmark(
      ("Encode/" + name + "/" + sizeName(s)).c_str(),
      [&s, options, floats](benchmark::State& state) {
        const Frame& source = floats ? s.rgba_float : s.rgba8;
        std::vector<std::uint8_t> out;
        for (auto _ : state) {
          if (Status st = encodeImage(source, options, out); !st) {
            state.SkipWithError(st.error().message.c_str());
            break;
          }
          benchmark::DoNotOptimize(out.data());
        }
        state.counters["bytes"] = static_cast<double>(out.size());
        Result<Frame> back = decodeImage(out);
        if (!back) {
          state.SkipWithError(back.error().message.c_str());
          return;
        }
        if (options.format == ImageFormat::Jpeg) {
          state.counters["psnr_db"] = test::compareFrames(s.rgba8, *back).psnr_db;
        } else if (back->type == PixelType::Rgba8) {
          state.counters["max_diff_levels"] = test::compareFrames(s.rgba8, *back).max_abs_diff;
        } else {
          double worst = 0;  // in 8-bit levels, against the source's c / 255
          for (std::size_t i = 0; i < back->rgba_float.size(); ++i) {
            worst = std::max(
                worst,
                std::abs(double(back->rgba_float[i]) - double(s.rgba_float.rgba_float[i])) * 255.0);
          }
          state.counters["max_diff_levels"] = worst;
        }
      })
      ->Unit(benchmark::kMillisecond);
}

}  // namespace
}  // namespace dextwin::render

int main(int argc, char** argv) {
  using namespace dextwin::render;
  benchmark::Initialize(&argc, argv);
  Result<EglContext> context = EglContext::create({});
  if (!context) {
    std::fprintf(stderr, "no GL context: %s\n", context.error().message.c_str());
    return 1;
  }
  const std::array<ShaderSource, 2> stages{
      {{GL_VERTEX_SHADER, kVertex}, {GL_FRAGMENT_SHADER, kFragment}}};
  Result<Program> program = buildProgram(stages, "bench shaded sphere");
  if (!program) {
    std::fprintf(stderr, "%s\n", program.error().message.c_str());
    return 1;
  }
  {
    const VertexArray vao = VertexArray::create();
    std::array<Scene, 2> scenes{{{1280, 720, {}, {}, {}}, {1920, 1080, {}, {}, {}}}};
    for (Scene& s : scenes) {
      if (!drawScene(s, *program, vao)) return 1;
    }
    for (Scene& s : scenes) registerReadback(s);
    for (Scene& s : scenes) {
      EncodeOptions jpeg80{.format = ImageFormat::Jpeg, .jpeg_quality = 80};
      EncodeOptions jpeg90{.format = ImageFormat::Jpeg, .jpeg_quality = 90};
      EncodeOptions png1{.format = ImageFormat::Png8, .png_compression = 1};
      EncodeOptions png6{.format = ImageFormat::Png8, .png_compression = 6};
      EncodeOptions png16{.format = ImageFormat::Png16, .png_compression = 1};
      EncodeOptions exr{.format = ImageFormat::Exr};  // half, zip
      registerEncode(s, "JpegQ80", jpeg80, false);
      registerEncode(s, "JpegQ90", jpeg90, false);
      registerEncode(s, "Png8L1", png1, false);
      registerEncode(s, "Png8L6", png6, false);
      registerEncode(s, "Png16L1", png16, true);
      registerEncode(s, "ExrHalfZip", exr, true);
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
  }
  program->reset();
  return 0;
}
