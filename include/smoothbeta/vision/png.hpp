// PNG images read with libpng, without OpenCV's image codecs: loading libopencv_imgcodecs
// brings in 140 shared libraries (GDAL, DICOM, video codecs) and about a quarter of a second of
// start-up, which a robot loop asking about one image per trial pays every time (issue 10,
// item 5). PNG is the format `smoothbeta render` writes and most cameras' drivers save
// losslessly. The pixels are those cv::imread(path, cv::IMREAD_COLOR) gives (tested).
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace smoothbeta::vision {

// Whether the file starts with the 8-byte PNG signature (false if it cannot be read).
bool is_png_file(const std::string& path);

// Whether read_png decodes this PNG itself: 8 bits per sample (grey, grey + alpha, RGB, RGBA)
// or a palette of any depth, or grey below 8 bits. Other kinds (16 bits per sample, and grey
// or RGB with a transparent colour, whose conversions OpenCV makes in ways of its own) are
// left to cv::imread. False for a file that is not a readable PNG.
bool png_is_plain(const std::string& path);

// The image as 8-bit BGR (alpha dropped, grey repeated in the three channels).
// smoothbeta::FileError naming the file and libpng's reason when it is missing, not a PNG,
// damaged or truncated, or of a kind png_is_plain refuses.
cv::Mat read_png(const std::string& path);

}  // namespace smoothbeta::vision
