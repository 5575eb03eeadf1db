// The pixel limit on OpenCV's allocations (image_read.hpp).
#include "smoothbeta/vision/image_read.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "smoothbeta/error.hpp"
#include "smoothbeta/limits.hpp"
#include "smoothbeta/vision/image_header.hpp"

namespace smoothbeta::vision {
namespace {

// The limits of the innermost PixelLimitScope alive on this thread; 0 outside every scope.
thread_local std::uint64_t t_max_pixels = 0;
thread_local std::uint64_t t_file_bytes = 0;
// What the last refusal on this thread said: a decoder that makes a working matrix catches
// every exception of its own reading (cv::imread then returns an empty image), and this is how
// imread_within_limits still tells the limit from damage.
thread_local std::string t_refusal;

// OpenCV's default allocator, wrapped: a new matrix is checked against this thread's limit and
// then allocated by the allocator that was the default before. The matrices it returns belong
// to that allocator (OpenCV frees a matrix through the allocator that made it), so this one
// only ever allocates.
class LimitingAllocator final : public cv::MatAllocator {
 public:
  explicit LimitingAllocator(cv::MatAllocator* next) : next_(next) {}

  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, std::size_t* step,
                         cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    // data != nullptr wraps memory the caller owns: nothing is allocated.
    if (t_max_pixels != 0 && data == nullptr) check(dims, sizes, type);
    return next_->allocate(dims, sizes, type, data, step, flags, usage);
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    return next_->allocate(u, flags, usage);
  }
  void deallocate(cv::UMatData* u) const override { next_->deallocate(u); }

 private:
  [[noreturn]] static void refuse(const std::string& message) {
    t_refusal = message;
    throw LimitError(message);
  }

  static void check(int dims, const int* sizes, int type) {
    if (dims == 2) {
      const DeclaredSize size{static_cast<std::uint64_t>(sizes[1]),
                              static_cast<std::uint64_t>(sizes[0])};
      if (!exceeds_pixel_limit(size, t_max_pixels)) return;
      // The file's bytes in memory, in one row (no bigger than the file, so no bomb).
      const std::uint64_t row_bytes = size.width * CV_ELEM_SIZE(type);
      if (size.height == 1 && row_bytes <= t_file_bytes) return;
      refuse(pixel_limit_message(size, t_max_pixels));
    }
    // Decoders make 2-D matrices only; an n-dimensional one is held to the same count.
    std::uint64_t elements = 1;
    std::string shape;
    for (int d = 0; d < dims; ++d) {
      const auto n = static_cast<std::uint64_t>(sizes[d]);
      shape += (d == 0 ? "" : " x ") + std::to_string(n);
      if (n != 0 && elements > t_max_pixels / n)
        elements = t_max_pixels + 1;
      else
        elements *= n;
    }
    if (elements > t_max_pixels)
      refuse("a matrix of " + shape + " elements, more than the limit of " +
             std::to_string(t_max_pixels) +
             " pixels (InputLimits::max_image_pixels; --max-pixels)");
  }

  cv::MatAllocator* next_;
};

// Installed once (a function-local static: thread-safe, and ready even for a PixelLimitScope
// made by another static initializer), and at the latest when the library loads (kInstalled),
// before a program starts threads of its own, since OpenCV's default allocator is one pointer
// that every cv::Mat reads. Never freed: matrices may still be made and freed while static
// objects are destroyed at exit.
bool install_limiting_allocator() {
  static const bool installed = [] {
    cv::Mat::setDefaultAllocator(new LimitingAllocator(cv::Mat::getDefaultAllocator()));
    return true;
  }();
  return installed;
}
[[maybe_unused]] const bool kInstalled = install_limiting_allocator();

// DICOM files: 128 bytes of preamble, then "DICM" (what OpenCV's DICOM decoder looks for).
// Debian's OpenCV hands them to GDCM, whose reader stops the whole process with a failed
// assertion on some damaged files (found by fuzz_image: 142 bytes), where no handler can help.
// A grasping camera does not write DICOM; such a file is refused before any decoder sees it.
void refuse_dicom(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[132];
  if (in.read(head, sizeof head) && std::memcmp(head + 128, "DICM", 4) == 0)
    throw FileError(path,
                    "a DICOM file, which is not read (OpenCV's DICOM decoder can stop the program "
                    "on a damaged file): convert it to PNG or TIFF");
}

}  // namespace

PixelLimitScope::PixelLimitScope(std::uint64_t max_pixels, std::uint64_t file_bytes)
    : previous_pixels_(t_max_pixels), previous_bytes_(t_file_bytes) {
  install_limiting_allocator();
  if (max_pixels == 0) throw std::invalid_argument("PixelLimitScope: max_pixels must be > 0");
  t_max_pixels = max_pixels;
  t_file_bytes = file_bytes;
}

PixelLimitScope::~PixelLimitScope() {
  t_max_pixels = previous_pixels_;
  t_file_bytes = previous_bytes_;
}

cv::Mat imread_within_limits(const std::string& path, int flags) {
  check_declared_size(path);
  refuse_dicom(path);
  try {
    std::error_code ec;
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    const PixelLimitScope limit(input_limits().max_image_pixels, ec ? 0 : bytes);
    t_refusal.clear();
    cv::Mat image = cv::imread(path, flags);
    if (image.empty() && !t_refusal.empty()) throw FileError(path, t_refusal);
    return image;
  } catch (const LimitError& e) {
    throw FileError(path, e.what());
  } catch (const cv::Exception& e) {
    // Some decoders (TIFF) throw rather than return an empty image: found by fuzz_image.
    throw FileError(
        path, "cannot decode the image (" + (e.err.empty() ? std::string(e.what()) : e.err) + ")");
  }
}

}  // namespace smoothbeta::vision
