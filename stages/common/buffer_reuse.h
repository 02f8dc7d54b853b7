// Reusing output buffers safely in a pipelined engine.
#pragma once

#include <opencv2/core.hpp>

namespace dirtflow::stages {

/// (Re)allocates `buffer` as size x type, reusing its memory only when nothing
/// else holds a reference to it. A result handed out earlier (a frame still in
/// flight) keeps its data; cv::Mat::create alone would overwrite it in place.
inline void reuse_or_create(cv::Mat& buffer, cv::Size size, int type) {
  if (buffer.u != nullptr && buffer.u->refcount > 1) buffer.release();
  buffer.create(size, type);
}

}  // namespace dirtflow::stages
