#include <shadelab/scene/budget.h>

#include <cstdio>

namespace shadelab::scene {

std::string humanBytes(double bytes) {
  char buf[32];
  if (bytes >= 1e12) std::snprintf(buf, sizeof buf, "%.3g TB", bytes / 1e12);
  else if (bytes >= 1e9) std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  else if (bytes >= 1e6) std::snprintf(buf, sizeof buf, "%.3g MB", bytes / 1e6);
  else if (bytes >= 1e3) std::snprintf(buf, sizeof buf, "%.3g kB", bytes / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f B", bytes);
  return buf;
}

std::string humanCount(double n) {
  char buf[32];
  if (n >= 1e12) std::snprintf(buf, sizeof buf, "%.3g", n);
  else if (n >= 1e6) std::snprintf(buf, sizeof buf, "%.3gM", n / 1e6);
  else if (n >= 1e4) std::snprintf(buf, sizeof buf, "%.3gk", n / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f", n);
  return buf;
}

void RenderBudget::chargeTriangles(std::uint64_t triangles, const std::string& where, std::uint64_t local) {
  // Compared before adding, so a count near 2^64 cannot wrap the total.
  if (triangles > m_limits.maxTriangles || m_triangles > m_limits.maxTriangles - triangles) {
    const std::uint64_t elsewhere = m_triangles > local ? m_triangles - local : 0;
    const double own = double(triangles) + double(m_triangles - elsewhere);
    throw BudgetExceeded(where + ": " + humanCount(own) + " triangles" +
                         (elsewhere > 0 ? " and " + humanCount(double(elsewhere)) + " elsewhere in the scene" : "") +
                         "; the limit is " + humanCount(double(m_limits.maxTriangles)) +
                         " (raise it with --max-triangles)");
  }
  m_triangles += triangles;
}

void RenderBudget::requireBytes(std::uint64_t bytes, const std::string& where) const {
  if (bytes <= m_limits.maxBytes && m_bytes <= m_limits.maxBytes - bytes) return;
  throw BudgetExceeded(where + ": needs " + humanBytes(double(bytes)) + " more (" + humanBytes(double(m_bytes)) +
                       " already); the limit is " + humanBytes(double(m_limits.maxBytes)) +
                       " (raise it with --max-bytes)");
}

void RenderBudget::chargeBytes(std::uint64_t bytes, const std::string& where, std::uint64_t local) {
  if (bytes > m_limits.maxBytes || m_bytes > m_limits.maxBytes - bytes) {
    const std::uint64_t elsewhere = m_bytes > local ? m_bytes - local : 0;
    throw BudgetExceeded(
        where + ": needs " + humanBytes(double(bytes)) + " more (" + humanBytes(double(m_bytes)) + " already" +
        (elsewhere > 0 && local > 0 ? ", " + humanBytes(double(elsewhere)) + " of it elsewhere in the scene" : "") +
        "); the limit is " + humanBytes(double(m_limits.maxBytes)) + " (raise it with --max-bytes)");
  }
  m_bytes += bytes;
}

void RenderBudget::refundBytes(std::uint64_t bytes) { m_bytes -= bytes < m_bytes ? bytes : m_bytes; }

void RenderBudget::chargeBytesOnce(const void* resource, std::uint64_t bytes, const std::string& where) {
  if (m_charged.count(resource) > 0) return;
  chargeBytes(bytes, where);
  m_charged.insert(resource);
}

}  // namespace shadelab::scene
