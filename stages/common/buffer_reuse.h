// Reusing output buffers safely in a pipelined engine.
#pragma once

#include <atomic>
#include <opencv2/core.hpp>

namespace dirtflow::stages {

/// (Re)allocates `buffer` as size x type, reusing its memory only when nothing
/// else holds a reference to it. A result handed out earlier (a frame still in
/// flight) keeps its data; cv::Mat::create alone would overwrite it in place.
///
/// The reference count is shared with the threads that hold the frames, which drop
/// their references with an atomic decrement inside OpenCV: it is read atomically,
/// and with acquire order, so that a count of 1 also means every access of the
/// thread that let go happened before this one reuses the memory.
inline void reuse_or_create(cv::Mat& buffer, cv::Size size, int type) {
  if (buffer.u != nullptr &&
      std::atomic_ref<int>(buffer.u->refcount).load(std::memory_order_acquire) > 1)
    buffer.release();
  buffer.create(size, type);
}

}  // namespace dirtflow::stages
