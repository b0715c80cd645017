#include <gtest/gtest.h>

#include "common/error.h"
#include "render/gl_context.h"
#include "render/renderer.h"
#include "render/segmentation.h"

namespace hrssm::render {
namespace {

TEST(GlBackend, ParsesNamesAndRoundTrips) {
  for (GlBackend b : {GlBackend::Auto, GlBackend::OSMesa, GlBackend::EGL}) {
    EXPECT_EQ(parse_backend(backend_name(b)), b);
  }
  EXPECT_THROW(parse_backend("vulkan"), UsageError);
  EXPECT_THROW(parse_backend("OSMesa"), UsageError);
}

TEST(GlBackend, AutoResolvesToAConcreteBackend) {
  EXPECT_NE(resolved_backend(), GlBackend::Auto);
}

TEST(GlBackend, SoftwareRenderersAreRecognised) {
  EXPECT_TRUE(detail::is_software_renderer("llvmpipe (LLVM 15.0.6, 256 bits)"));
  EXPECT_TRUE(detail::is_software_renderer("softpipe"));
  EXPECT_FALSE(detail::is_software_renderer("NVIDIA H100 80GB HBM3/PCIe/SSE2"));
  EXPECT_FALSE(detail::is_software_renderer("AMD Radeon RX 7900 XTX (radeonsi, navi31)"));
}

TEST(GlBackend, ChangingTheBackendAfterRenderingIsAUsageError) {
  auto ctx = detail::thread_context();  // commits the process backend
  const GlBackend used = ctx->backend();
  EXPECT_EQ(resolved_backend(), used);
  EXPECT_NO_THROW(set_default_backend(used));  // same backend again is fine
  const GlBackend other = used == GlBackend::EGL ? GlBackend::OSMesa : GlBackend::EGL;
  EXPECT_THROW(set_default_backend(other), UsageError);
}

// Decoding is pure: segid+1 in R (low), G, B bytes; 0 = background.
TEST(Segmentation, DecodesIdColours) {
  std::vector<int32_t> table = {7, kSegNonGeom, 3};  // segid 0 -> geom 7, 1 -> site, 2 -> geom 3
  const uint8_t row[] = {0, 0, 0,  1, 0, 0,  2, 0, 0,  3, 0, 0,  4, 0, 0,  0, 1, 0};
  int32_t out[6];
  decode_segmentation_row(row, 6, table, out);
  EXPECT_EQ(out[0], kSegBackground);
  EXPECT_EQ(out[1], 7);
  EXPECT_EQ(out[2], kSegNonGeom);
  EXPECT_EQ(out[3], 3);
  EXPECT_EQ(out[4], kSegNonGeom);  // code 4 = segid 3: not in the scene
  EXPECT_EQ(out[5], kSegNonGeom);  // code 256 = segid 255
}

TEST(Segmentation, TableMapsSegidsToGeomIds) {
  mjvScene scn;
  mjv_defaultScene(&scn);
  mjvGeom geoms[3] = {};
  geoms[0].segid = 0; geoms[0].objtype = mjOBJ_GEOM; geoms[0].objid = 5;
  geoms[1].segid = 2; geoms[1].objtype = mjOBJ_SITE; geoms[1].objid = 0;
  geoms[2].segid = 1; geoms[2].objtype = mjOBJ_GEOM; geoms[2].objid = 9;
  scn.geoms = geoms;
  scn.ngeom = 3;
  std::vector<int32_t> table;
  build_segid_table(scn, table);
  EXPECT_EQ(table, (std::vector<int32_t>{5, 9, kSegNonGeom}));
}

}  // namespace
}  // namespace hrssm::render
