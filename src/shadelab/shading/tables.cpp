// The tables over (n.v, roughness) as the build integrated them (make_tables_tool.cpp writes
// shading_tables.inc from computeDfgTable, computeGgxSpecularAlbedoTable and
// computeSheenAlbedoTable), and their bilinear lookups. The only file that holds their
// numbers, so that the tool is built from the integrators alone.
#include <shadelab/shading/dfg.h>
#include <shadelab/shading/energy.h>
#include <shadelab/shading/shading.h>
#include <shadelab/shading/sheen.h>
#include <shadelab/shading/table_lookup.h>

#include <cstddef>
#include <iterator>

namespace shadelab::shading {

namespace {

#include "shading_tables.inc"

static_assert(std::size(kDfgTableData) == std::size_t(3 * kDfgTableSize * kDfgTableSize));
static_assert(std::size(kGgxSpecularAlbedoTableData) == std::size_t(kGgxAlbedoTableSize * kGgxAlbedoTableSize));
static_assert(std::size(kSheenAlbedoTableData) == std::size_t(kSheenAlbedoTableSize * kSheenAlbedoTableSize));

}  // namespace

const std::vector<float>& dfgTable(int* size) {
  static const std::vector<float> table(std::begin(kDfgTableData), std::end(kDfgTableData));
  if (size != nullptr) *size = kDfgTableSize;
  return table;
}

vec3 dfgTerms(float NoV, float roughness) { return dfgTermsFrom(dfgTable(nullptr).data(), NoV, roughness); }

const std::vector<float>& ggxSpecularAlbedoTable(int* size) {
  static const std::vector<float> table(std::begin(kGgxSpecularAlbedoTableData), std::end(kGgxSpecularAlbedoTableData));
  if (size != nullptr) *size = kGgxAlbedoTableSize;
  return table;
}

float ggxSpecularAlbedo(float NoV, float roughness) {
  const int size = kGgxAlbedoTableSize;
  return bilinearTableLookup(size, NoV, roughness,
                             [&](int i, int j) { return kGgxSpecularAlbedoTableData[std::size_t(j * size + i)]; });
}

float ggxEnergyCompensation(float NoV, float roughness) {
  return ggxEnergyCompensationFactor(ggxSpecularAlbedo(NoV, roughness));
}

const std::vector<float>& sheenAlbedoTable(int* size) {
  static const std::vector<float> table(std::begin(kSheenAlbedoTableData), std::end(kSheenAlbedoTableData));
  if (size != nullptr) *size = kSheenAlbedoTableSize;
  return table;
}

float sheenAlbedo(float NoV, float sheenRoughness) {
  const int size = kSheenAlbedoTableSize;
  return bilinearTableLookup(size, NoV, sheenRoughness,
                             [&](int i, int j) { return kSheenAlbedoTableData[std::size_t(j * size + i)]; });
}

}  // namespace shadelab::shading
