#include <dirtflow/stats.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

namespace dirtflow {

void LatencyRecorder::add(double seconds) {
  std::lock_guard lock(mutex_);
  ++count_;
  sum_ += seconds;
  max_ = std::max(max_, seconds);
  if (reservoir_.size() < capacity_) {
    reservoir_.push_back(seconds);
    return;
  }
  // Keep the new sample with probability capacity / count, in a random slot.
  rng_ ^= rng_ << 13;
  rng_ ^= rng_ >> 7;
  rng_ ^= rng_ << 17;
  const std::size_t slot = static_cast<std::size_t>(rng_ % count_);
  if (slot < capacity_) reservoir_[slot] = seconds;
}

std::size_t LatencyRecorder::count() const {
  std::lock_guard lock(mutex_);
  return count_;
}

LatencySummary LatencyRecorder::summary() const {
  std::vector<double> samples;
  std::size_t count;
  double sum, max;
  {
    std::lock_guard lock(mutex_);
    samples = reservoir_;
    count = count_;
    sum = sum_;
    max = max_;
  }
  LatencySummary s = LatencySummary::of(std::move(samples));
  s.count = count;
  s.mean = count ? sum / double(count) : 0.0;
  s.max = max;
  return s;
}

LatencySummary LatencySummary::of(std::vector<double> samples) {
  LatencySummary s;
  s.count = samples.size();
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  s.mean = std::accumulate(samples.begin(), samples.end(), 0.0) / double(samples.size());
  // Nearest-rank percentiles.
  auto pct = [&](double p) {
    const auto rank = static_cast<std::size_t>(std::ceil(p * double(samples.size())));
    return samples[std::clamp<std::size_t>(rank, 1, samples.size()) - 1];
  };
  s.p50 = pct(0.50);
  s.p95 = pct(0.95);
  s.p99 = pct(0.99);
  s.max = samples.back();
  return s;
}

namespace {

std::string ms(double seconds) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", seconds * 1e3);
  return buf;
}

nlohmann::json latency_json(const LatencySummary& l) {
  return {{"count", l.count},      {"mean_ms", l.mean * 1e3}, {"p50_ms", l.p50 * 1e3},
          {"p95_ms", l.p95 * 1e3}, {"p99_ms", l.p99 * 1e3},   {"max_ms", l.max * 1e3}};
}

}  // namespace

std::string RunStats::table() const {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-20s %-26s %7s %7s %7s %9s %9s %9s %9s %9s\n", "node",
                "plugin", "frames", "skipped", "failed", "mean ms", "p50 ms", "p95 ms", "p99 ms",
                "busy s");
  out << line;
  for (const auto& n : nodes) {
    std::snprintf(line, sizeof line, "%-20s %-26s %7llu %7llu %7llu %9s %9s %9s %9s %9.3f\n",
                  n.name.c_str(), n.plugin.c_str(), (unsigned long long)n.frames,
                  (unsigned long long)n.skipped, (unsigned long long)n.failed,
                  ms(n.latency.mean).c_str(), ms(n.latency.p50).c_str(), ms(n.latency.p95).c_str(),
                  ms(n.latency.p99).c_str(), n.busy_seconds);
    out << line;
  }
  std::snprintf(line, sizeof line,
                "frames: %llu in, %llu done, %llu skipped, %llu failed | %.1f frames/s over %.2f s "
                "| %d threads, max_in_flight %d (peak %llu)\n",
                (unsigned long long)frames_in, (unsigned long long)frames_done,
                (unsigned long long)frames_skipped, (unsigned long long)frames_failed,
                frames_per_second, wall_seconds, threads, max_in_flight,
                (unsigned long long)max_frames_in_flight);
  out << line;
  std::snprintf(line, sizeof line,
                "end-to-end latency: mean %s ms, p50 %s ms, p95 %s ms, p99 %s ms\n",
                ms(end_to_end.mean).c_str(), ms(end_to_end.p50).c_str(), ms(end_to_end.p95).c_str(),
                ms(end_to_end.p99).c_str());
  out << line;
  for (const auto& r : skip_reasons) out << "skipped: " << r << "\n";
  for (const auto& f : failures)
    out << "failed: frame " << f.frame << " in node '" << f.node << "': " << f.message << "\n";
  for (const auto& r : source_report) out << "source: " << r << "\n";
  if (aborted) out << "aborted: " << abort_reason << "\n";
  for (const auto& e : errors) out << "error: " << e << "\n";
  return out.str();
}

std::string RunStats::json() const {
  nlohmann::json j;
  j["graph"] = graph;
  j["threads"] = threads;
  j["max_in_flight"] = max_in_flight;
  j["frames"] = {{"in", frames_in},
                 {"done", frames_done},
                 {"skipped", frames_skipped},
                 {"failed", frames_failed}};
  j["max_frames_in_flight"] = max_frames_in_flight;
  j["wall_seconds"] = wall_seconds;
  j["frames_per_second"] = frames_per_second;
  j["end_to_end_latency"] = latency_json(end_to_end);
  j["nodes"] = nlohmann::json::array();
  for (const auto& n : nodes) {
    j["nodes"].push_back({{"name", n.name},
                          {"plugin", n.plugin},
                          {"frames", n.frames},
                          {"skipped", n.skipped},
                          {"failed", n.failed},
                          {"passed_through", n.passed_through},
                          {"latency", latency_json(n.latency)},
                          {"busy_seconds", n.busy_seconds}});
  }
  j["failures"] = nlohmann::json::array();
  for (const auto& f : failures)
    j["failures"].push_back({{"frame", f.frame}, {"node", f.node}, {"message", f.message}});
  j["skip_reasons"] = skip_reasons;
  j["source_report"] = source_report;
  j["aborted"] = aborted;
  if (aborted) j["abort_reason"] = abort_reason;
  j["errors"] = errors;
  // replace: a path or name that is not UTF-8 (any byte string is a valid Linux path) must not
  // abort the run at its end; the bad bytes become U+FFFD.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace dirtflow
