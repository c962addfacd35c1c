#include <shadelab/import/budget.h>

namespace shadelab::import {

Budget::Budget(const ImportLimits& limits, std::string fileName)
    : m_limits(limits),
      m_file(std::move(fileName)),
      m_own(scene::RenderLimits{limits.maxTriangles, limits.maxBytes}),
      m_account(limits.render ? limits.render : &m_own) {}

void Budget::chargeBytes(std::uint64_t bytes, const std::string& where) {
  m_account->chargeBytes(bytes, m_file + ": " + where, m_bytes);
  m_bytes += bytes;
}

void Budget::chargeTriangles(std::uint64_t triangles, const std::string& where) {
  m_account->chargeTriangles(triangles, m_file + ": " + where, m_triangles);
  m_triangles += triangles;
}

}  // namespace shadelab::import
