// The host/device contract has one definition (shaders/shared/): the
// specialisation constants every pass declares are the list's, with the list's
// ids, read back from the embedded SPIR-V the device gets.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "vk/compute_passes.h"
#include "vk/shader_library.h"

using namespace ember;

namespace {

// SpecId decorations (OpDecorate %x SpecId N) of a SPIR-V module.
std::set<uint32_t> specIds(std::span<const uint32_t> words) {
  constexpr uint32_t kOpDecorate = 71, kDecorationSpecId = 1;
  std::set<uint32_t> ids;
  for (size_t i = 5; i < words.size();) {  // after the 5-word header
    const uint32_t count = words[i] >> 16, op = words[i] & 0xFFFFu;
    if (count == 0) break;
    if (op == kOpDecorate && count >= 4 && words[i + 2] == kDecorationSpecId) ids.insert(words[i + 3]);
    i += count;
  }
  return ids;
}

}  // namespace

TEST(Contract, PassesDeclareTheListedSpecialisationConstants) {
  const std::set<uint32_t> listed(vkx::kSpecConstantIds.begin(), vkx::kSpecConstantIds.end());
  ASSERT_EQ(listed.size(), size_t(EMBER_SPEC_COUNT));
  for (uint32_t k = 0; k < EMBER_SPEC_COUNT; ++k) EXPECT_EQ(vkx::kSpecConstantIds[k], k) << "ids are 0.. in list order";
  std::set<uint32_t> seen;
  for (const char* pass : {"generate_camera_rays", "track_segments", "integrate_next_events", "scatter", "accumulate_film",
                           "compact_paths", "size_path_list", "render_paths"}) {
    auto words = vkx::shaderSpirv(pass);
    ASSERT_FALSE(words.empty()) << pass;
    for (uint32_t id : specIds(words)) {
      EXPECT_TRUE(listed.count(id)) << pass << " declares specialisation constant " << id << ", not in EMBER_SPEC_CONSTANTS";
      seen.insert(id);
    }
  }
  EXPECT_EQ(seen, listed) << "every listed constant is read by some pass";
  // The host's values follow the list: defaults as the shaders declare them.
  vkx::SpecConstants d;
  EXPECT_EQ(d.values()[0], uint32_t(EMBER_FILTER_TRILINEAR));
  EXPECT_EQ(d.values()[5], uint32_t(EMBER_EFFECTS_ALL));
}
