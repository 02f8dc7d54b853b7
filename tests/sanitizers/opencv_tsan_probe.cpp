// Reports that dirtflow's eval gets under ThreadSanitizer, made here by OpenCV alone or with one
// header-only dirtflow function: the tsan_probe_* tests run it without and with
// tests/sanitizers/tsan.supp, so each suppression there is shown to match a report from the
// library it names, in the smallest program that makes it.
//
//   opencv_tsan_probe codecs         encode and decode one PNG on the main thread
//   opencv_tsan_probe lazy-matop     two threads, one after the other, assign a matrix expression
//   opencv_tsan_probe shared-buffer  a worker reuses its buffer while a frame's copy is dropped
//   opencv_tsan_probe two-encoders   two threads, one after the other, encode a PNG
#include <atomic>
#include <cstdio>
#include <cstring>
#include <functional>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/buffer_reuse.h"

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

// Runs `work(0)` in one thread, then `work(1)` in a second one that starts its work only after
// the first has finished. The relaxed flag orders the two threads without telling TSan, so a
// library's lazily made state that the second reads is reported as TSan sees it in the eval.
void in_two_threads_one_after_the_other(const std::function<void(int)>& work) {
  std::atomic<bool> first_done{false};
  std::thread first([&] {
    work(0);
    first_done.store(true, std::memory_order_relaxed);
  });
  std::thread second([&] {
    while (!first_done.load(std::memory_order_relaxed)) std::this_thread::yield();
    work(1);
  });
  first.join();
  second.join();
}

// cv::Mat::zeros returns an expression whose operation object libopencv_core makes on first use
// (a function-local static). The second thread finds it made and reads it without taking the
// static's guard; that read is inline in dirtflow's code, the guard check in the library that
// TSan does not see.
int assign_an_expression_in_two_threads() {
  int rows[2] = {0, 0};
  in_two_threads_one_after_the_other([&rows](int index) {
    cv::Mat ids;
    ids = cv::Mat::zeros(cv::Size(16, 8), CV_8U);
    rows[index] = ids.rows;
  });
  return rows[0] == 8 && rows[1] == 8 ? 0 : 1;
}

// A worker's buffer that a frame still shares (stages/common/buffer_reuse.h): the worker reads
// the reference count, finds the frame's reference and lets go of the buffer; then another
// thread drops the frame's copy, the last reference, and frees the data. The decrement that
// orders the two is an atomic inside libopencv_core (cv::Mat::release is not inline), so TSan
// sees the read and the free but nothing between them. The relaxed flag orders the threads
// without telling TSan.
int reuse_a_buffer_that_a_frame_shares() {
  cv::Mat buffer(16, 16, CV_8U, cv::Scalar(0));
  cv::Mat frame_copy = buffer;
  std::atomic<bool> reused{false};
  std::thread frame_thread([&] {
    while (!reused.load(std::memory_order_relaxed)) std::this_thread::yield();
    frame_copy.release();
  });
  dirtflow::stages::reuse_or_create(buffer, cv::Size(16, 16), CV_8U);
  reused.store(true, std::memory_order_relaxed);
  frame_thread.join();
  return buffer.rows == 16 && frame_copy.empty() ? 0 : 1;
}

// The first codec call of a process makes libopencv_imgcodecs' codec list (a function-local
// static), each encoder with its description string. cv::imencode copies every encoder's
// description to find the one for the extension; a second thread that encodes later finds the
// list made and copies those strings without the guard check TSan could see (inlined in the
// uninstrumented library). No codec call may come first on the main thread: the list would then
// be made before the threads start, which TSan sees.
int encode_a_png_in_two_threads() {
  std::size_t bytes[2] = {0, 0};
  in_two_threads_one_after_the_other([&bytes](int index) {
    std::vector<unsigned char> png;
    cv::imencode(".png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), png);
    bytes[index] = png.size();
  });
  return bytes[0] > 0 && bytes[0] == bytes[1] ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "codecs") == 0) return encode_and_decode_a_png();
  if (argc == 2 && std::strcmp(argv[1], "lazy-matop") == 0)
    return assign_an_expression_in_two_threads();
  if (argc == 2 && std::strcmp(argv[1], "shared-buffer") == 0)
    return reuse_a_buffer_that_a_frame_shares();
  if (argc == 2 && std::strcmp(argv[1], "two-encoders") == 0) return encode_a_png_in_two_threads();
  std::fprintf(stderr, "usage: %s codecs|lazy-matop|shared-buffer|two-encoders\n", argv[0]);
  return 2;
}
