#include "adhuc/sources/frame_feed.hpp"

#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

#include "adhuc/error.hpp"

namespace adhuc {

struct FrameFeed::State {
  std::vector<SequenceOpener> sequences;
  Parameters p;

  mutable std::mutex mutex;
  std::condition_variable changed;           // a frame queued, room made, the end, or stop
  std::deque<std::optional<Arrival>> queue;  // (optional: GCC 12 warned moving out of a plain one)
  Counts counts;
  bool finished = false;  // the reader has queued everything it will
  bool stop = false;      // the feed is being destroyed
  std::exception_ptr error;
  std::thread reader;

  void read();
  // False when stopping.
  bool push(Arrival a);
  bool waitUntil(Clock::time_point t);
};

bool FrameFeed::State::waitUntil(Clock::time_point t) {
  std::unique_lock lock(mutex);
  return !changed.wait_until(lock, t, [&] { return stop; });
}

bool FrameFeed::State::push(Arrival a) {
  std::unique_lock lock(mutex);
  if (p.whenFull == WhenFull::Wait)
    changed.wait(lock, [&] { return stop || queue.size() < p.capacity; });
  if (stop) return false;
  if (queue.size() >= p.capacity) {  // DropQueued: the engine is behind
    // All of them: what the engine gets next stays a run of consecutive
    // frames, which the temporal filter needs (one frame dropped at a time
    // would leave a gap every few frames, and every gap restarts it).
    counts.dropped += queue.size();
    queue.clear();
  }
  a.arrived = Clock::now();
  queue.emplace_back(std::move(a));
  counts.mostQueued = std::max(counts.mostQueued, queue.size());
  changed.notify_all();
  return true;
}

void FrameFeed::State::read() {
  try {
    // The pace's clock starts at the first frame, as a sensor's does when it
    // starts streaming: opening the first source is not the stream's time.
    std::optional<Clock::time_point> start;
    std::uint64_t k = 0;  // frames of the whole stream so far
    std::optional<std::int64_t> lastIndex;
    double lastTimestampS = 0, periodS = 1.0 / 30.0;  // the last sequence's frame period
    auto limitReached = [&] { return p.totalFrames >= 0 && k >= std::uint64_t(p.totalFrames); };
    for (std::size_t s = 0; s < sequences.size() && !limitReached(); ++s) {
      auto source = sequences[s].open();
      const double joinS = periodS;  // the gap at the join: one period of the stream so far
      // Where this sequence's first frame goes in the stream: the first
      // sequence keeps its numbers and times, a later one follows on.
      std::optional<std::int64_t> firstIndex;
      double firstTimestampS = 0;
      std::int64_t baseIndex = 0;
      double baseTimestampS = 0;
      for (std::int64_t n = 0; p.framesPerSequence < 0 || n < p.framesPerSequence; ++n) {
        if (limitReached()) break;
        {
          const std::lock_guard lock(mutex);
          if (stop) return;
        }
        auto f = source->next();
        if (!f) break;
        {
          const std::lock_guard lock(mutex);
          ++counts.read;
        }
        if (p.continuous) {
          if (!firstIndex) {
            firstIndex = f->index;
            firstTimestampS = f->timestampS;
            baseIndex = lastIndex ? *lastIndex + 1 : f->index;
            baseTimestampS = lastIndex ? lastTimestampS + joinS : f->timestampS;
          }
          f->index = baseIndex + (f->index - *firstIndex);  // gaps within a sequence stay
          f->timestampS = baseTimestampS + (f->timestampS - firstTimestampS);
        }
        lastIndex = f->index;
        lastTimestampS = f->timestampS;
        if (source->camera().fps > 0) periodS = 1.0 / source->camera().fps;
        if (p.paceHz > 0) {
          const auto since = [&](std::uint64_t frames) {
            return std::chrono::duration_cast<Clock::duration>(
                std::chrono::duration<double>(double(frames) / p.paceHz));
          };
          const auto now = Clock::now();
          if (!start) start = now;
          const auto release = *start + since(k);
          // Late: a whole period after its time (the source is slower than
          // the pace: the simulator rendering, a disk, opening the next
          // scene). The clock then restarts from this frame, as a sensor's
          // goes on from now rather than sending what it missed in a burst.
          if (now > release + since(1)) {
            start = now - since(k);
            const std::lock_guard lock(mutex);
            ++counts.late;
          } else if (!waitUntil(release)) {
            return;
          }
        }
        ++k;
        if (!push(Arrival{std::move(*f), s, {}})) return;
      }
    }
  } catch (...) {
    const std::lock_guard lock(mutex);
    error = std::current_exception();
  }
  const std::lock_guard lock(mutex);
  finished = true;
  changed.notify_all();
}

FrameFeed::FrameFeed(std::vector<SequenceOpener> sequences, const Parameters& parameters)
    : state_(std::make_unique<State>()) {
  if (parameters.capacity < 1) throw InvalidArgument("FrameFeed: capacity must be at least 1");
  if (!(parameters.paceHz >= 0) || !std::isfinite(parameters.paceHz))
    throw InvalidArgument("FrameFeed: the pace must be a finite rate >= 0");
  state_->p = parameters;
  state_->sequences = std::move(sequences);
  state_->reader = std::thread([s = state_.get()] { s->read(); });
}

FrameFeed::~FrameFeed() {
  {
    const std::lock_guard lock(state_->mutex);
    state_->stop = true;
    state_->changed.notify_all();
  }
  state_->reader.join();
}

std::optional<FrameFeed::Arrival> FrameFeed::next() {
  std::unique_lock lock(state_->mutex);
  state_->changed.wait(lock, [&] { return !state_->queue.empty() || state_->finished; });
  if (state_->queue.empty()) {
    if (state_->error) std::rethrow_exception(std::exchange(state_->error, nullptr));
    return std::nullopt;
  }
  std::optional<Arrival> a;
  a.swap(state_->queue.front());
  state_->queue.pop_front();
  ++state_->counts.delivered;
  state_->changed.notify_all();  // room for a waiting reader
  return a;
}

FrameFeed::Counts FrameFeed::counts() const {
  const std::lock_guard lock(state_->mutex);
  Counts c = state_->counts;
  c.queued = state_->queue.size();
  return c;
}

}  // namespace adhuc
