// A view folder's index, views.json (docs/DATASET.md), and then each view it lists. The folder
// holds only the index, so a view whose files pass the index's checks names views.json itself,
// and loading it must refuse that as an image.
#include <filesystem>

#include "fuzz_util.hpp"
#include "smoothbeta/vision/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace smoothbeta;
  static const bool limited = (fuzz::use_small_limits(), true);
  static const std::string dir = [] {
    const std::string d = fuzz::scratch_dir() + "/views";
    std::filesystem::create_directories(d);
    return d;
  }();
  (void)limited;
  fuzz::write_input("views/views.json", data, size);
  fuzz::expect_own_errors([&] {
    const vision::ViewSet set = vision::read_view_set(dir);
    for (const vision::ViewRecord& view : set.views)
      fuzz::expect_own_errors([&] { vision::load_view(set, view); });
  });
  return 0;
}
