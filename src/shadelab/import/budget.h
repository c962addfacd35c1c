// What one load may allocate, charged before each allocation so a hostile count is refused
// before it costs memory. A load within a render (ImportLimits::render set, as
// ModelLibrary does for prepareScene) draws from the render's budget, so the limits cover
// the whole scene; alone it has ImportLimits' own.
#pragma once

#include <shadelab/import/model.h>
#include <shadelab/scene/budget.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace shadelab::import {

using scene::humanBytes;
using scene::humanCount;

class Budget {
 public:
  Budget(const ImportLimits& limits, std::string fileName);

  // Charges `bytes`; throws scene::BudgetExceeded "<file>: <where>: needs N bytes; ... the
  // limit is M (raise it with --max-bytes)" when the running total would pass maxBytes.
  void chargeBytes(std::uint64_t bytes, const std::string& where);
  // The same for triangles against maxTriangles.
  void chargeTriangles(std::uint64_t triangles, const std::string& where);

  const ImportLimits& limits() const { return m_limits; }
  const std::string& fileName() const { return m_file; }
  // This load's own charges (the render's budget may hold others).
  std::uint64_t bytes() const { return m_bytes; }
  std::uint64_t triangles() const { return m_triangles; }

 private:
  ImportLimits m_limits;
  std::string m_file;
  scene::RenderBudget m_own;
  scene::RenderBudget* m_account;
  std::uint64_t m_bytes = 0;
  std::uint64_t m_triangles = 0;
};

}  // namespace shadelab::import
