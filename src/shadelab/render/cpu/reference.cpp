#include <shadelab/render/cpu/reference.h>

#include <shadelab/core/error.h>
#include <shadelab/render/cpu/raster.h>
#include <shadelab/shading/frame.h>
#include <shadelab/shading/lighting.h>
#include <shadelab/shading/shadow.h>
#include <shadelab/shading/texture.h>

#include <glm/geometric.hpp>

#include <optional>

namespace shadelab::render::cpu {

namespace {

// A fragment's varyings at window point (X, Y) (1/256 pixel): the vertices' varyings weighted
// by their barycentric coordinates E_i / sum_j E_j, each E_i divided by the vertex's w_clip
// for perspective-correct interpolation (GL 4.6 section 14.6.1, eq. 14.9), in double,
// rounded to float once.
Varyings interpolate(const SetupTriangle& tri, const std::array<Varyings, 3>& v, std::int64_t X, std::int64_t Y,
                     bool perspective) {
  const EdgeEquations e(tri);
  double weight[3], sum = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    weight[i] = double(e.at(i, X, Y)) * (perspective ? double(tri.invW[i]) : 1.0);
    sum += weight[i];
  }
  Varyings out{};
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = float((weight[0] * double(v[0][k]) + weight[1] * double(v[1][k]) + weight[2] * double(v[2][k])) / sum);
  return out;
}

glm::vec3 vec3At(const Varyings& v, int offset) {
  return glm::vec3(v[std::size_t(offset)], v[std::size_t(offset + 1)], v[std::size_t(offset + 2)]);
}
glm::vec4 vec4At(const Varyings& v, int offset) { return glm::vec4(vec3At(v, offset), v[std::size_t(offset + 3)]); }

// A frame's samples, per pixel (GL rows) and sample: depth, colour, writes.
struct Samples {
  int width = 0, height = 0, count = 1;
  std::vector<float> depth;
  std::vector<glm::vec4> color;
  std::vector<std::uint16_t> writes;
  std::size_t at(int x, int y, int s) const {
    return (std::size_t(y) * std::size_t(width) + std::size_t(x)) * std::size_t(count) + std::size_t(s);
  }
};

// A fragment leaving the fragment shader: its colour and alpha.
struct FragmentColor {
  glm::vec3 color{0.0f};
  float alpha = 1.0f;
};

class Reference {
 public:
  Reference(const FrameContext& frame, float* texels, std::size_t rowStride, RenderStats& stats)
      : m_frame(frame), m_texels(texels), m_rowStride(rowStride), m_stats(stats) {
    m_samples.width = frame.width;
    m_samples.height = frame.height;
    m_samples.count = frame.samples->count;
    const std::size_t n = std::size_t(frame.width) * std::size_t(frame.height) * std::size_t(m_samples.count);
    m_samples.depth.assign(n, 1.0f);
    m_samples.color.assign(n, frame.clearColor);
    m_samples.writes.assign(frame.countWrites ? n : 0, 0);
    if (frame.shadows) {
      m_sampler.texels = frame.shadows->texels.get();
      m_sampler.layerSize = frame.shadows->setup.layerSize;
    }
  }

  // Every step in order, every triangle of its item in order.
  void draw() {
    for (const StepShading& step : m_frame.steps) {
      const std::size_t triangles = m_frame.scene->items[step.item].mesh->triangleCount();
      for (std::size_t t = 0; t < triangles; ++t) drawTriangle(step, t);
    }
    m_stats.vertexInvocations += m_frame.window.size();
  }

  // The mean of each pixel's samples (linear, unclamped; alpha = coverage) and its most
  // written sample's count.
  void resolve(Image& image, Image* writeCounts) const {
    for (int y = 0; y < m_frame.height; ++y)
      for (int x = 0; x < m_frame.width; ++x) {
        glm::vec4 sum(0.0f);
        std::uint16_t writes = 0;
        for (int s = 0; s < m_samples.count; ++s) {
          sum += m_samples.color[m_samples.at(x, y, s)];
          if (writeCounts) writes = std::max(writes, m_samples.writes[m_samples.at(x, y, s)]);
        }
        image.at(x, m_frame.height - 1 - y) = m_samples.count == 1 ? sum : sum * (1.0f / float(m_samples.count));
        if (writeCounts) writeCounts->at(x, m_frame.height - 1 - y) = glm::vec4(float(writes), 0.0f, 0.0f, 1.0f);
      }
  }

 private:
  // scene.vert: the clip position and varyings of one vertex of the step's item; gouraud's
  // colour lit here, shadows with the vertex normal.
  ClipVertex vertexShader(const StepShading& step, std::uint32_t vertex) const {
    ClipVertex out{vertexClip(m_frame, step, vertex), vertexVaryings(m_frame, step, vertex)};
    if (m_frame.shading == scene::Shading::Gouraud && !m_frame.shadowPass) {
      const glm::vec3 n = vec3At(out.varyings, kVaryingNormal);
      const glm::vec3 c =
          light(step.constants, vec3At(out.varyings, kVaryingPosition), n, vec4At(out.varyings, kVaryingTangent), n);
      for (int k = 0; k < 3; ++k) out.varyings[std::size_t(kVaryingColor + k)] = c[k];
    }
    return out;
  }

  // flat.geom: triangle `triangle` of the step's item lit once at the centroid of its world
  // positions, with the face normal and the summed tangent (vertex 0's handedness).
  glm::vec3 triangleShader(const StepShading& step, std::size_t triangle) const {
    const std::vector<std::uint32_t>& indices = m_frame.scene->items[step.item].mesh->indices;
    std::array<Varyings, 3> v;
    for (std::size_t k = 0; k < 3; ++k)
      v[k] = vertexVaryings(m_frame, step, std::uint32_t(step.vertexBase + indices[3 * triangle + k]));
    const glm::vec3 p0 = vec3At(v[0], kVaryingPosition), p1 = vec3At(v[1], kVaryingPosition),
                    p2 = vec3At(v[2], kVaryingPosition);
    const glm::vec3 n = shading::triangleFaceNormal(p0, p1, p2);
    const glm::vec3 tangent =
        vec3At(v[0], kVaryingTangent) + vec3At(v[1], kVaryingTangent) + vec3At(v[2], kVaryingTangent);
    return light(step.constants, (p0 + p1 + p2) * (1.0f / 3.0f), n, glm::vec4(tangent, v[0][kVaryingTangent + 3]), n);
  }

  // scene.frag (or shadow_depth.frag's value, in the alpha-free colour's x): the fragment at
  // window offset (dX, dY) from vertex 0 with varyings `at`; nothing when it is discarded.
  std::optional<FragmentColor> fragmentShader(const StepShading& step, const SetupTriangle& tri,
                                              const std::array<Varyings, 3>& v, const Varyings& at, std::int32_t dX,
                                              std::int32_t dY, glm::vec3 flatColor) const {
    if (step.path == ShadingPath::ShadowDepth)
      return FragmentColor{glm::vec3(shading::shadowDepth(*m_frame.depthLight, vec3At(at, kVaryingPosition))), 1.0f};
    ShadeConstants material = step.constants;
    glm::vec4 base(1.0f);
    float alpha = step.opacity;
    UvFootprint uv;
    const scene::MaterialTextures* tex = step.textures;
    if (tex) {
      uv = uvFootprint(attributePlanes(tri, v, kVaryingUv, kTexturedPlanes, m_frame.perspective), dX, dY);
      base = sampleSlot(tex->baseColor, uv) * uv.vertexColor;
      alpha = shading::surfaceAlpha(int(tex->alphaMode), step.opacity, base.w, tex->alphaCutoff);
      if (tex->alphaMode == scene::AlphaMode::Mask && alpha == 0.0f) return std::nullopt;  // discard
    }
    if (m_frame.shading == scene::Shading::Flat) return FragmentColor{flatColor * glm::vec3(base), alpha};
    if (m_frame.shading == scene::Shading::Gouraud)
      return FragmentColor{vec3At(at, kVaryingColor) * glm::vec3(base), alpha};
    // Phong: the normal re-normalized, the geometric normal for shadows from the triangle.
    const glm::vec3 p = vec3At(at, kVaryingPosition);
    const glm::vec3 n = glm::normalize(vec3At(at, kVaryingNormal));
    const glm::vec4 tangent = vec4At(at, kVaryingTangent);
    const glm::vec3 ng = phongShadowNormal(n, faceNormal(v));
    if (!tex) return FragmentColor{light(material, p, n, tangent, ng), alpha};
    glm::vec3 shadingNormal = n;
    if (tex->normal)
      shadingNormal = glm::normalize(
          shading::perturbNormal(n, glm::vec3(tangent), tangent.w, sampleSlot(tex->normal, uv), tex->normal->scale));
    material.surface = texturedSurface(step.constants.surface, *tex, uv, base, n, tangent);
    material.emissive =
        shading::surfaceEmission(material.surface, step.constants.emissive * glm::vec3(sampleSlot(tex->emissive, uv)));
    const float occlusionR = tex->occlusion ? sampleSlot(tex->occlusion, uv).x : 1.0f;
    const float occlusionStrength = tex->occlusion ? tex->occlusion->scale : 0.0f;
    return FragmentColor{light(material, p, shadingNormal, tangent, ng, occlusionR, occlusionStrength), alpha};
  }

  // shading::shadeAll at p with each light's shadow visibility (ng the geometric normal).
  glm::vec3 light(const ShadeConstants& material, glm::vec3 p, glm::vec3 n, glm::vec4 tangent, glm::vec3 ng,
                  float occlusionR = 1.0f, float occlusionStrength = 0.0f) const {
    const ShadeFrameConstants& view = m_frame.view;
    float visibility[scene::kMaxLights];
    std::fill_n(visibility, view.lightCount, 1.0f);
    if (m_frame.shadows) {
      float rows[kShadowRows];
      shadowVisibility(m_frame, m_sampler, p, ng, rows);
      for (int i = 0; i < view.lightCount; ++i)
        if (view.lightShadow[i] >= 0) visibility[i] = rows[view.lightShadow[i]];
    }
    return shading::shadeAll(material, view.lights, view.lightCount, {view.eye, view.towardCamera, view.orthographic},
                             p, n, tangent, visibility, occlusionR, occlusionStrength, view.environment);
  }

  // One triangle of a step: its vertices shaded, clipped to the near plane and the guard band,
  // each piece of the clipped polygon set up and rasterized.
  void drawTriangle(const StepShading& step, std::size_t triangle) {
    const std::vector<std::uint32_t>& indices = m_frame.scene->items[step.item].mesh->indices;
    std::array<ClipVertex, kMaxPolygon> polygon;
    for (std::size_t k = 0; k < 3; ++k)
      polygon[k] = vertexShader(step, std::uint32_t(step.vertexBase + indices[3 * triangle + k]));
    std::array<WindowVertex, kMaxPolygon> window;
    const int count = clipToWindow(m_frame, polygon, window);
    std::optional<glm::vec3> flatColor;
    for (int k = 1; k + 1 < count; ++k) {
      SetupTriangle tri;
      const std::array<std::uint32_t, 3> corners = {0u, std::uint32_t(k), std::uint32_t(k + 1)};
      if (!setupTriangle(m_frame, {window[0], window[std::size_t(k)], window[std::size_t(k + 1)]}, corners, step.cull,
                         tri))
        continue;
      ++m_stats.trianglesDrawn;
      if (step.flatColors && !flatColor) flatColor = triangleShader(step, triangle);
      std::array<Varyings, 3> v;
      for (std::size_t i = 0; i < 3; ++i) v[i] = polygon[tri.vertex[i]].varyings;
      rasterize(step, tri, v, flatColor.value_or(glm::vec3(0.0f)));
    }
  }

  // Every sample of the triangle's box: covered when every edge function is at least its
  // threshold (the top-left rule), kept when nearer than the stored depth (GL_LESS); a pixel
  // with kept samples is one fragment, shaded at the pixel centre and written to those samples.
  void rasterize(const StepShading& step, const SetupTriangle& tri, const std::array<Varyings, 3>& v,
                 glm::vec3 flatColor) {
    const EdgeEquations e(tri);
    const DepthPlane zPlane(tri);
    const SamplePattern& pattern = *m_frame.samples;
    for (int r = tri.rowMin; r <= tri.rowMax; ++r)
      for (int c = tri.colMin; c <= tri.colMax; ++c) {
        unsigned mask = 0;
        std::array<float, kMaxSamples> z{};
        for (int s = 0; s < pattern.count; ++s) {
          const std::int64_t X = std::int64_t(c) * kSubpixelOne + pattern.fixed[std::size_t(s)].x;
          const std::int64_t Y = std::int64_t(r) * kSubpixelOne + pattern.fixed[std::size_t(s)].y;
          bool covered = true;
          for (std::size_t i = 0; i < 3; ++i) covered = covered && e.at(i, X, Y) >= tri.threshold[i];
          z[std::size_t(s)] = zPlane.at(X, Y);
          if (covered && z[std::size_t(s)] < m_samples.depth[m_samples.at(c, r, s)]) mask |= 1u << s;
        }
        if (mask == 0) continue;
        const std::int64_t X = std::int64_t(c) * kSubpixelOne + kHalfPixel,
                           Y = std::int64_t(r) * kSubpixelOne + kHalfPixel;
        const std::optional<FragmentColor> f =
            fragmentShader(step, tri, v, interpolate(tri, v, X, Y, m_frame.perspective), std::int32_t(X - tri.x[0]),
                           std::int32_t(Y - tri.y[0]), flatColor);
        if (f) write(step, c, r, mask, z, *f);
      }
  }

  // The per-sample operations: depth written unless the step blends, colour replaced or
  // blended (render::drawOrder's blended steps), the write counted; in the shadow pass the
  // light depth into the map texel.
  void write(const StepShading& step, int c, int r, unsigned mask, const std::array<float, kMaxSamples>& z,
             const FragmentColor& f) {
    ++m_stats.fragmentInvocations;
    for (int s = 0; s < m_samples.count; ++s) {
      if (!(mask & (1u << s))) continue;
      const std::size_t i = m_samples.at(c, r, s);
      if (!step.blend) m_samples.depth[i] = z[std::size_t(s)];
      if (m_texels) {
        m_texels[std::size_t(r) * m_rowStride + std::size_t(c)] = f.color.x;
        continue;
      }
      m_samples.color[i] = step.blend ? blendOver(f.color, f.alpha, m_samples.color[i]) : glm::vec4(f.color, 1.0f);
      if (m_frame.countWrites) ++m_samples.writes[i];
    }
  }

  const FrameContext& m_frame;
  float* m_texels;
  std::size_t m_rowStride;
  RenderStats& m_stats;
  Samples m_samples;
  mutable shading::ShadowSampler m_sampler;  // its filters are non-const members
};

}  // namespace

void drawReference(const FrameContext& frame, Image* image, Image* writeCounts, float* texels, std::size_t rowStride,
                   RenderStats& stats) {
  SHADELAB_ASSERT(frame.shadowPass == (texels != nullptr), "render::cpu::drawReference(): texels iff the shadow pass");
  Reference reference(frame, texels, rowStride, stats);
  if (texels)
    for (int y = 0; y < frame.height; ++y)
      std::fill_n(texels + std::size_t(y) * rowStride, frame.width, frame.clearColor.x);
  reference.draw();
  if (image) reference.resolve(*image, writeCounts);
}

}  // namespace shadelab::render::cpu
