// Decoding an image file with OpenCV under the pixel limit (limits.hpp), for every format
// OpenCV reads, not only those whose headers image_header.hpp knows.
//
// Why a limit of our own: OpenCV's decoders allocate the image their header declares before
// reading a byte of its data, and OpenCV's limit on that (OPENCV_IO_MAX_IMAGE_PIXELS, a gigapixel
// by default) is read from the environment once, when libopencv_imgcodecs loads, so a program
// cannot set it from its own options. A 19-byte PPM whose header declares 9999 x 99999 pixels
// made cv::imread ask for 3 GB (found by fuzz_image). PixelLimitScope holds every matrix OpenCV
// allocates to the limit instead, whatever the format.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace smoothbeta::vision {

// While one is alive, every cv::Mat that this thread allocates through OpenCV's default
// allocator (what a decoder's output image and its working matrices use) with more than
// `max_pixels` elements (rows x columns, any number of channels) throws smoothbeta::LimitError
// saying the size and the limit, before any memory is taken. One kind is let through: a
// single row of at most `file_bytes` bytes, which is what a decoder that reads the whole file
// into memory first makes (OpenCV's WebP decoder does), and which takes no more memory than
// the file already does. Other threads are not affected; scopes nest (the inner one's limits
// hold until it ends). The allocator that enforces this is installed as OpenCV's default when
// the library loads, and passes every other allocation on unchanged; a program that sets an
// allocator of its own (cv::Mat::setDefaultAllocator) after that loses the limit.
class PixelLimitScope {
 public:
  explicit PixelLimitScope(std::uint64_t max_pixels, std::uint64_t file_bytes = 0);
  ~PixelLimitScope();
  PixelLimitScope(const PixelLimitScope&) = delete;
  PixelLimitScope& operator=(const PixelLimitScope&) = delete;

 private:
  std::uint64_t previous_pixels_;
  std::uint64_t previous_bytes_;
};

// cv::imread(path, flags) under input_limits().max_image_pixels: the size the header declares
// is checked first where the format is known (check_declared_size), then the decoding runs in
// a PixelLimitScope. FileError naming the file for a limit passed, for an exception of OpenCV's
// (some decoders throw on damage), and for a DICOM file, which is refused unread (OpenCV's
// DICOM decoder, GDCM, aborts the process on some damaged ones). An empty matrix where the
// decoder gives up, as cv::imread returns one, so that the caller can say what it expected.
cv::Mat imread_within_limits(const std::string& path, int flags);

}  // namespace smoothbeta::vision
