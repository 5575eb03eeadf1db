// Writes the contact sheet of the descriptor bank (docs/features_contact_sheet.png):
//   build/bin/contact_sheet docs/features_contact_sheet.png
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "smoothbeta/vision/filter_bank.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: contact_sheet OUT.png\n";
    return 2;
  }
  const smoothbeta::vision::FilterBank bank;
  if (!cv::imwrite(argv[1], bank.contact_sheet())) {
    std::cerr << "contact_sheet: error: cannot write " << argv[1] << "\n";
    return 2;
  }
  std::cout << "wrote the " << bank.size() << " kernels to " << argv[1] << "\n";
  return 0;
}
