#include <dirtflow/frame_tee.h>

#include <algorithm>
#include <chrono>
#include <set>
#include <stdexcept>

namespace dirtflow {

// A frame's inputs as the source wrote them, kept until every run has taken them.
struct FrameTee::Inputs {
  double timestamp = 0;
  OrganizedCloud cloud;
  Pose world_from_camera = Pose::Identity();
  std::optional<CameraIntrinsics> intrinsics;
};

// The source a consumer's runner gets: its own instance of the plugin's source (created by the
// plugin's factory, so the scene data lands in this run's context), with frames from the tee.
class FrameTee::ConsumerSource : public Source {
 public:
  ConsumerSource(FrameTee& tee, std::size_t consumer, std::shared_ptr<Source> own)
      : tee_(tee), consumer_(consumer), own_(std::move(own)) {}
  ~ConsumerSource() override { tee_.release(consumer_); }

  bool next(Frame& frame) override { return tee_.next(consumer_, own_, frame); }
  std::optional<std::size_t> size_hint() const override { return own_->size_hint(); }
  std::vector<std::string> report() const override { return tee_.report(own_); }

 private:
  FrameTee& tee_;
  const std::size_t consumer_;
  const std::shared_ptr<Source> own_;
};

FrameTee::FrameTee(std::size_t consumers, std::size_t window)
    : window_(std::max<std::size_t>(1, window)),
      position_(consumers, 0),
      attached_(consumers, true) {}

FrameTee::~FrameTee() = default;

NodeConfig FrameTee::source_for(const NodeConfig& source, std::size_t consumer) {
  if (!source.spec || !source.spec->create_source)
    throw std::invalid_argument("FrameTee: node '" + source.name + "' is not a source");
  if (consumer >= position_.size())
    throw std::out_of_range("FrameTee: consumer " + std::to_string(consumer) + " of " +
                            std::to_string(position_.size()));
  auto spec = std::make_unique<PluginSpec>(*source.spec);
  spec->create_source = [this, consumer, create = source.spec->create_source](
                            const NodeContext& ctx) -> std::unique_ptr<Source> {
    std::shared_ptr<Source> own = create(ctx);
    if (!own) return nullptr;  // the runner says "its factory returned nothing"
    return std::make_unique<ConsumerSource>(*this, consumer, std::move(own));
  };
  NodeConfig config = source;
  config.spec = spec.get();
  std::lock_guard lock(mutex_);
  specs_.push_back(std::move(spec));
  return config;
}

void FrameTee::release(std::size_t consumer) {
  std::lock_guard lock(mutex_);
  if (consumer >= attached_.size() || !attached_[consumer]) return;
  attached_[consumer] = false;
  drop_taken();
  changed_.notify_all();
}

FrameTeeStats FrameTee::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::uint64_t FrameTee::slowest_position() const {
  std::uint64_t slowest = first_ + buffer_.size();
  for (std::size_t c = 0; c < position_.size(); ++c)
    if (attached_[c]) slowest = std::min(slowest, position_[c]);
  return slowest;
}

void FrameTee::drop_taken() {
  const std::uint64_t slowest = slowest_position();
  while (first_ < slowest && !buffer_.empty()) {
    buffer_.pop_front();
    ++first_;
  }
}

bool FrameTee::next(std::size_t consumer, const std::shared_ptr<Source>& own, Frame& frame) {
  std::unique_lock lock(mutex_);
  if (!reader_) reader_ = own;  // the first run to ask reads for all of them
  for (;;) {
    const std::uint64_t position = position_[consumer];
    const std::uint64_t end = first_ + buffer_.size();
    if (position < end) {
      std::unique_ptr<Inputs>& inputs = buffer_[position - first_];
      // The last run to take a frame gets it moved; the others a copy of their own.
      bool last = true;
      for (std::size_t c = 0; c < position_.size(); ++c)
        if (c != consumer && attached_[c] && position_[c] <= position) last = false;
      frame.timestamp = inputs->timestamp;
      frame.world_from_camera = inputs->world_from_camera;
      frame.intrinsics = inputs->intrinsics;
      if (last) {
        frame.cloud = std::move(inputs->cloud);
      } else {
        frame.cloud.points = inputs->cloud.points.clone();
        frame.cloud.colour = inputs->cloud.colour.clone();
      }
      ++position_[consumer];
      ++stats_.frames_handed_out;
      drop_taken();
      changed_.notify_all();
      return true;
    }
    if (ended_) {
      if (!error_.empty()) throw std::runtime_error(error_);
      return false;
    }
    if (!reading_ && buffer_.size() < window_) {
      // Read the next frame with the lock released, so that the other runs keep taking the
      // frames already read meanwhile.
      reading_ = true;
      lock.unlock();
      Frame read;
      bool more = false;
      std::string error;
      const auto start = std::chrono::steady_clock::now();
      try {
        more = reader_->next(read);
      } catch (const std::exception& e) {
        error = e.what();
      } catch (...) {
        error = "unknown exception";  // what the runner says of a source's non-standard throw
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (error.empty() && more && !read.slots().names().empty())
        error =
            "the source wrote frame slots, which a FrameTee does not carry (read each run's "
            "frames separately)";
      lock.lock();
      reading_ = false;
      stats_.read_seconds += seconds;
      if (!error.empty() || !more) {
        ended_ = true;
        error_ = error;
      } else {
        auto inputs = std::make_unique<Inputs>();
        inputs->timestamp = read.timestamp;
        inputs->cloud = std::move(read.cloud);
        inputs->world_from_camera = read.world_from_camera;
        inputs->intrinsics = read.intrinsics;
        buffer_.push_back(std::move(inputs));
        ++stats_.frames_read;
        stats_.peak_buffered = std::max(stats_.peak_buffered, buffer_.size());
      }
      changed_.notify_all();
      continue;
    }
    // Another run is reading, or this one is `window` frames ahead of the slowest.
    changed_.wait(lock);
  }
}

std::vector<std::string> FrameTee::report(const std::shared_ptr<Source>& own) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return !reading_; });  // a report while reading would race with it
  return reader_ ? reader_->report() : own->report();
}

std::string FrameTee::source_difference(const NodeConfig& a, const NodeConfig& b) {
  if (a.plugin != b.plugin) return "source plugin " + a.plugin + " vs " + b.plugin;
  std::set<std::string> names;
  for (const auto& [name, value] : a.params.values()) names.insert(name);
  for (const auto& [name, value] : b.params.values()) names.insert(name);
  for (const auto& name : names) {
    const auto ia = a.params.values().find(name), ib = b.params.values().find(name);
    const std::string va = ia == a.params.values().end() ? "(unset)" : format_value(ia->second);
    const std::string vb = ib == b.params.values().end() ? "(unset)" : format_value(ib->second);
    if (va != vb) return "source parameter " + name + ": " + va + " vs " + vb;
  }
  return "";
}

}  // namespace dirtflow
