// Two reports that dirtflow's eval gets under ThreadSanitizer, made here by OpenCV alone, without
// any dirtflow code: the tsan_probe_* tests run it without and with tests/sanitizers/tsan.supp,
// so each suppression there is shown to match a report from the library it names, and the report
// to need no help from dirtflow.
//
//   opencv_tsan_probe codecs      encode and decode one PNG on the main thread
//   opencv_tsan_probe lazy-matop  two threads, one after the other, assign a matrix expression
#include <atomic>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace {

// OpenCV's first codec call builds its codec list, and Debian's OpenCV includes GDAL's decoder,
// whose construction registers GDAL's drivers: GDAL takes two of its own mutexes in both orders
// there, on this one thread.
int encode_and_decode_a_png() {
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), png);
  const cv::Mat back = cv::imdecode(png, cv::IMREAD_COLOR);
  return back.rows == 8 ? 0 : 1;
}

// cv::Mat::zeros returns an expression whose operation object libopencv_core makes on first use
// (a function-local static). The second thread finds it made and reads it without taking the
// static's guard; that read is inline in dirtflow's code, the guard check in the library that
// TSan does not see. The relaxed flag orders the two threads without telling TSan.
int assign_an_expression_in_two_threads() {
  std::atomic<bool> first_done{false};
  int rows[2] = {0, 0};
  auto assign = [&rows](int index) {
    cv::Mat ids;
    ids = cv::Mat::zeros(cv::Size(16, 8), CV_8U);
    rows[index] = ids.rows;
  };
  std::thread first([&] {
    assign(0);
    first_done.store(true, std::memory_order_relaxed);
  });
  std::thread second([&] {
    while (!first_done.load(std::memory_order_relaxed)) std::this_thread::yield();
    assign(1);
  });
  first.join();
  second.join();
  return rows[0] == 8 && rows[1] == 8 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "codecs") == 0) return encode_and_decode_a_png();
  if (argc == 2 && std::strcmp(argv[1], "lazy-matop") == 0)
    return assign_an_expression_in_two_threads();
  std::fprintf(stderr, "usage: %s codecs|lazy-matop\n", argv[0]);
  return 2;
}
