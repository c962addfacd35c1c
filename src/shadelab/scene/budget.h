// One budget per render: what the scene's meshes and textures may cost, cumulatively over
// scene primitives, model files and their textures. prepareScene() keeps one and charges
// each primitive; model files draw from it through the loader (import::Budget), so
// `--max-triangles` and `--max-bytes` bound the whole render. Charges come before the
// allocation they stand for, so a hostile count is refused before it costs memory.
#pragma once

#include <shadelab/core/error.h>

#include <cstdint>
#include <string>
#include <unordered_set>

namespace shadelab::scene {

struct RenderLimits {
  std::uint64_t maxTriangles = 50'000'000;  // every mesh, each instance counted
  std::uint64_t maxBytes = 4ull << 30;      // meshes, decoded textures, files being read
};

// The error of a budget exceeded: an input error (exit 3) that texture decoding passes on
// instead of turning it into a warning.
class BudgetExceeded : public Error {
 public:
  explicit BudgetExceeded(std::string message) : Error(std::move(message), ErrorKind::BadInput) {}
};

class RenderBudget {
 public:
  explicit RenderBudget(RenderLimits limits = {}) : m_limits(limits) {}

  // Adds `triangles`; throws BudgetExceeded "<where>: 5.24M triangles and 47.2M elsewhere
  // in the scene; the limit is 50M (raise it with --max-triangles)" when the total would
  // pass the limit. `local`: how much of the total so far is the caller's own (a model
  // file's earlier meshes), so that the message tells it from the rest of the scene.
  void chargeTriangles(std::uint64_t triangles, const std::string& where, std::uint64_t local = 0);
  // The same for bytes: "<where>: needs 1.2 GB more (3.1 GB already, 2.9 GB of it elsewhere
  // in the scene); the limit is 4.29 GB (raise it with --max-bytes)".
  void chargeBytes(std::uint64_t bytes, const std::string& where, std::uint64_t local = 0);
  // Throws as chargeBytes would, without charging: for an upper bound checked before
  // building something whose exact cost is charged once it is built.
  void requireBytes(std::uint64_t bytes, const std::string& where) const;
  // Gives back bytes charged for memory that is freed again (a file's text once parsed).
  void refundBytes(std::uint64_t bytes);

  // Resources several objects share (a model file's meshes, a texture) cost their bytes
  // once per render: chargeBytesOnce charges them unless `resource` was charged before,
  // markCharged records one whose bytes were charged piecewise while it was made.
  void chargeBytesOnce(const void* resource, std::uint64_t bytes, const std::string& where);
  void markCharged(const void* resource) { m_charged.insert(resource); }

  const RenderLimits& limits() const { return m_limits; }
  std::uint64_t triangles() const { return m_triangles; }
  std::uint64_t bytes() const { return m_bytes; }

 private:
  RenderLimits m_limits;
  std::uint64_t m_triangles = 0;
  std::uint64_t m_bytes = 0;
  std::unordered_set<const void*> m_charged;
};

// "1.5 GB", "830 kB", "12 B": decimal units, three significant digits.
std::string humanBytes(double bytes);
// "25.6M", "830k", "12"; "8e+18" past a million million.
std::string humanCount(double n);

}  // namespace shadelab::scene
