#pragma once
// Sources read on their own thread into a bounded queue: how the engine keeps
// up with a sensor that does not wait for it. The policy (docs/reliability.md
// "Load"): a live stream never waits and never queues without limit; when a
// frame arrives to a full queue, the queued frames are dropped, all of them,
// and counted, and the new one is kept. So memory is at most `capacity`
// frames, a frame is at most `capacity` frames old when the engine takes it,
// and what the engine processes comes in runs of consecutive frames (the
// temporal filter needs 19 in a row). A file read as fast as the engine goes
// waits instead and drops nothing.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/frame.hpp"
#include "adhuc/sources/open.hpp"

namespace adhuc {

class FrameFeed {
 public:
  enum class WhenFull {
    Wait,        // the reader waits for room: every frame reaches the engine
    DropQueued,  // the reader never waits: a full queue's frames are dropped
  };
  struct Parameters {
    // Frames queued between the reader and the engine. Four frames are 133 ms
    // at 30 Hz: enough to ride out one slow frame, little enough that what is
    // reported is still about now.
    std::size_t capacity = 4;
    WhenFull whenFull = WhenFull::Wait;
    // > 0: frame k of the stream is released at start + k / paceHz of wall
    // time, as a sensor at that rate would deliver it (a recording or the
    // simulator played live); 0: as fast as the sources give them.
    double paceHz = 0;
    // The sequences as one stream: frames of a later sequence continue the
    // frame numbers and timestamps of the one before (a live stream has no
    // restarts); false: each sequence keeps its own.
    bool continuous = false;
    // At most this many frames of each sequence; -1: all.
    std::int64_t framesPerSequence = -1;
    // At most this many frames in all; -1: all.
    std::int64_t totalFrames = -1;
  };
  using Clock = std::chrono::steady_clock;
  struct Arrival {
    RgbdFrame frame;
    std::size_t sequence = 0;   // index into the sequences given
    Clock::time_point arrived;  // when the reader queued it
  };
  struct Counts {
    std::uint64_t read = 0;       // frames the sources gave
    std::uint64_t delivered = 0;  // frames next() handed out
    std::uint64_t dropped = 0;    // frames dropped because the queue was full
    std::uint64_t late = 0;       // paced frames the sources gave a period or more after their time
    std::size_t queued = 0;       // frames in the queue now
    std::size_t mostQueued = 0;   // the most frames ever queued at once
  };

  // Starts reading at once. Each sequence is opened on the reader's thread
  // when its turn comes, and only that thread reads it.
  FrameFeed(std::vector<SequenceOpener> sequences, const Parameters& parameters);
  // Stops the reader (at its next frame) and waits for it.
  ~FrameFeed();
  FrameFeed(const FrameFeed&) = delete;
  FrameFeed& operator=(const FrameFeed&) = delete;

  // The oldest queued frame; waits for one. nullopt after the last frame of
  // the last sequence. A source's error is rethrown here, after the frames
  // read before it.
  std::optional<Arrival> next();
  Counts counts() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace adhuc
