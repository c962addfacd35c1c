// The tables the build integrated (tables.cpp, written by make_tables_tool.cpp) are the
// integrals their headers define, bit for bit, at entries across the grid: the build step is
// wired to the current integrators and nothing is lost in writing the numbers out. (How close
// the integrals are to the truth is for dfg_test, energy_test and sheen_test.)
#include <shadelab/shading/dfg.h>
#include <shadelab/shading/energy.h>
#include <shadelab/shading/sheen.h>
#include <shadelab/shading/table_build.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>

namespace shadelab::shading {
namespace {

// Corners, edges and inner entries of a size x size grid.
template <class Check>
void forSampledEntries(int size, const Check& check) {
  for (int j : {0, 1, size / 3, size / 2, size - 2, size - 1})
    for (int i : {0, 1, size / 4, size / 2 + 1, size - 1}) {
      SCOPED_TRACE(testing::Message() << "entry (" << i << ", " << j << ")");
      check(i, j, std::max(float(i) / float(size - 1), kTableMinNoV), float(j) / float(size - 1));
    }
}

TEST(ShadingTables, TheBuildsTablesAreTheIntegralsBitForBit) {
  int size = 0;
  const std::vector<float>& dfg = dfgTable(&size);
  ASSERT_EQ(size, kDfgTableSize);
  ASSERT_EQ(dfg.size(), std::size_t(3 * size * size));
  forSampledEntries(size, [&](int i, int j, float NoV, float r) {
    const vec3 e = integrateDfg(NoV, r, kDfgTableSamples);
    const float* p = dfg.data() + 3 * (j * size + i);
    EXPECT_EQ(p[0], e.x);
    EXPECT_EQ(p[1], e.y);
    EXPECT_EQ(p[2], e.z);
  });
  const std::vector<float>& ggx = ggxSpecularAlbedoTable(&size);
  ASSERT_EQ(size, kGgxAlbedoTableSize);
  ASSERT_EQ(ggx.size(), std::size_t(size * size));
  forSampledEntries(size, [&](int i, int j, float NoV, float r) {
    EXPECT_EQ(ggx[std::size_t(j * size + i)], integrateGgxSpecularAlbedo(NoV, r, kGgxAlbedoTableSamples));
  });
  const std::vector<float>& sheen = sheenAlbedoTable(&size);
  ASSERT_EQ(size, kSheenAlbedoTableSize);
  ASSERT_EQ(sheen.size(), std::size_t(size * size));
  forSampledEntries(size, [&](int i, int j, float NoV, float r) {
    EXPECT_EQ(sheen[std::size_t(j * size + i)], float(integrateSheenAlbedo(NoV, r, kSheenAlbedoTableSteps)));
  });
}

// The lookups read the stored entries: an entry at a grid point, but for the rounding of the
// grid coordinate (a weight of a few ulps on the neighbour).
TEST(ShadingTables, LookupsAtGridPointsAreTheEntries) {
  int size = 0;
  const std::vector<float>& ggx = ggxSpecularAlbedoTable(&size);
  const std::vector<float>& sheen = sheenAlbedoTable(nullptr);
  const std::vector<float>& dfg = dfgTable(nullptr);
  for (int j : {0, 7, size - 1})
    for (int i : {3, size - 1}) {
      const float NoV = float(i) / float(size - 1), r = float(j) / float(size - 1);
      EXPECT_NEAR(ggxSpecularAlbedo(NoV, r), ggx[std::size_t(j * size + i)], 1e-6f);
      EXPECT_NEAR(sheenAlbedo(NoV, r), sheen[std::size_t(j * size + i)], 1e-6f);
      EXPECT_NEAR(dfgTerms(NoV, r).y, dfg[std::size_t(3 * (j * size + i) + 1)], 1e-6f);
    }
}

}  // namespace
}  // namespace shadelab::shading
