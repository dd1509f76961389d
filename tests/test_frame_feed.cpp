// FrameFeed: a source read on its own thread into a bounded queue
// (docs/reliability.md "Load"). Every test here waits on the feed's counts,
// never on a clock, so a loaded machine changes how long they take but not
// what they see.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "adhuc/adhuc.hpp"

using namespace adhuc;

namespace {

// `count` small frames numbered from `first`; with `failAt` >= 0, a DataError
// instead of that frame.
struct CountingSource final : FrameSource {
  CameraIntrinsics cam;
  std::int64_t first, count, failAt, at = 0;
  CountingSource(std::int64_t first, std::int64_t count, std::int64_t failAt)
      : first(first), count(count), failAt(failAt) {
    cam.width = 8;
    cam.height = 6;
    cam.cx = 3.5, cam.cy = 2.5;
    cam.fps = 30;
  }
  std::string name() const override { return "counting"; }
  const CameraIntrinsics& camera() const override { return cam; }

 protected:
  std::optional<RgbdFrame> read() override {
    if (at >= count) return std::nullopt;
    if (at == failAt) throw DataError("counting: frame " + std::to_string(first + at) + ": bad");
    RgbdFrame f;
    f.index = first + at;
    f.timestampS = double(f.index) / 30.0;
    f.camera = cam;
    f.depthM = Image<float>(8, 6, 1.0f);
    ++at;
    return f;
  }
};

SequenceOpener counting(std::int64_t first, std::int64_t count, std::int64_t failAt = -1) {
  return {"counting", std::nullopt, count,
          [=] { return std::unique_ptr<FrameSource>(new CountingSource(first, count, failAt)); },
          "counting", /*group=*/""};
}

// A source that reads frame i only once the test has allowed i + 1 frames:
// the test decides when frames arrive.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  std::uint64_t allowed = 0;
  void allow(std::uint64_t n) {
    const std::lock_guard lock(m);
    allowed = n;
    cv.notify_all();
  }
};
struct OpenGateAtExit {  // so that a failing test never leaves the reader blocked
  std::shared_ptr<Gate> gate;
  ~OpenGateAtExit() { gate->allow(std::numeric_limits<std::uint64_t>::max()); }
};
struct GatedSource final : FrameSource {
  std::shared_ptr<Gate> gate;
  CountingSource frames;
  std::uint64_t at = 0;
  GatedSource(std::shared_ptr<Gate> g, std::int64_t count)
      : gate(std::move(g)), frames(0, count, -1) {}
  std::string name() const override { return "gated"; }
  const CameraIntrinsics& camera() const override { return frames.cam; }

 protected:
  std::optional<RgbdFrame> read() override {
    if (frames.at >= frames.count) return std::nullopt;  // the end needs no permission
    std::unique_lock lock(gate->m);
    gate->cv.wait(lock, [&] { return at < gate->allowed; });
    ++at;
    lock.unlock();
    return frames.next();
  }
};

SequenceOpener gated(std::shared_ptr<Gate> gate, std::int64_t count) {
  return {"gated", std::nullopt, count,
          [=] { return std::unique_ptr<FrameSource>(new GatedSource(gate, count)); },
          "gated", /*group=*/""};
}

// Waits until `done` holds for the feed's counts.
template <class Done>
void waitFor(const FrameFeed& feed, Done done) {
  while (!done(feed.counts())) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

std::vector<std::int64_t> drain(FrameFeed& feed) {
  std::vector<std::int64_t> out;
  while (auto a = feed.next()) out.push_back(a->frame.index);
  return out;
}

}  // namespace

TEST(FrameFeed, ARecordingReachesTheEngineWholeAndInOrder) {
  FrameFeed::Parameters p;
  p.capacity = 2;
  FrameFeed feed({counting(0, 50), counting(0, 7)}, p);
  // The reader waits for room: with nobody taking, it stops at the capacity.
  waitFor(feed, [](const FrameFeed::Counts& c) { return c.queued == 2; });
  std::vector<std::int64_t> want;
  for (int i = 0; i < 50; ++i) want.push_back(i);
  for (int i = 0; i < 7; ++i) want.push_back(i);  // each sequence its own numbers
  std::vector<std::size_t> sequences;
  std::vector<std::int64_t> got;
  while (auto a = feed.next()) {
    got.push_back(a->frame.index);
    sequences.push_back(a->sequence);
  }
  EXPECT_EQ(got, want);
  EXPECT_EQ(sequences.front(), 0u);
  EXPECT_EQ(sequences.back(), 1u);
  const auto c = feed.counts();
  EXPECT_EQ(c.read, 57u);
  EXPECT_EQ(c.delivered, 57u);
  EXPECT_EQ(c.dropped, 0u);
  EXPECT_LE(c.mostQueued, 2u);
}

TEST(FrameFeed, ALiveStreamDropsAFullQueueAndCountsIt) {
  FrameFeed::Parameters p;
  p.capacity = 3;
  p.whenFull = FrameFeed::WhenFull::DropQueued;
  FrameFeed feed({counting(100, 40)}, p);
  // The engine takes nothing while all 40 frames arrive: the reader never
  // waits and memory stays at three frames. Frames 103, 106, ..., 139 each
  // find the queue full and replace the three queued before them.
  waitFor(feed, [](const FrameFeed::Counts& c) { return c.read == 40 && c.dropped == 39; });
  EXPECT_EQ(drain(feed), (std::vector<std::int64_t>{139}));
  const auto c = feed.counts();
  EXPECT_EQ(c.delivered, 1u);
  EXPECT_EQ(c.dropped, 39u);
  EXPECT_EQ(c.mostQueued, 3u);
}

TEST(FrameFeed, WhatALiveStreamDeliversComesInRunsOfConsecutiveFrames) {
  // An engine slightly slower than its sensor: it takes a frame after each
  // arrival but every fifth. The queue (4) grows by one frame per five and
  // is full after frame 19; frame 20 then replaces the four queued. So the
  // engine sees 0-15 and 20-39: one gap, not a gap every five frames (which
  // would restart the temporal filter over and over).
  auto gate = std::make_shared<Gate>();
  FrameFeed::Parameters p;
  p.capacity = 4;
  p.whenFull = FrameFeed::WhenFull::DropQueued;
  FrameFeed feed({gated(gate, 40)}, p);
  const OpenGateAtExit opened{gate};
  std::vector<std::int64_t> got;
  for (std::uint64_t n = 1; n <= 40; ++n) {
    gate->allow(n);
    waitFor(feed,
            [&](const FrameFeed::Counts& c) { return c.delivered + c.dropped + c.queued == n; });
    if (n % 5 != 0) got.push_back(feed.next()->frame.index);
  }
  for (auto a = feed.next(); a; a = feed.next()) got.push_back(a->frame.index);
  std::vector<std::int64_t> want;
  for (int i = 0; i <= 15; ++i) want.push_back(i);
  for (int i = 20; i <= 39; ++i) want.push_back(i);
  EXPECT_EQ(got, want);
  EXPECT_EQ(feed.counts().dropped, 4u);
}

TEST(FrameFeed, EveryFrameReadIsDeliveredInOrderOrCountedAsDropped) {
  FrameFeed::Parameters p;
  p.capacity = 4;
  p.whenFull = FrameFeed::WhenFull::DropQueued;
  FrameFeed feed({counting(0, 200)}, p);
  std::int64_t previous = -1;
  std::uint64_t got = 0;
  while (auto a = feed.next()) {
    EXPECT_GT(a->frame.index, previous);  // in order, whatever was dropped
    previous = a->frame.index;
    ++got;
  }
  const auto c = feed.counts();
  EXPECT_EQ(previous, 199);  // the last frame is never dropped: nothing comes after it
  EXPECT_EQ(c.read, 200u);
  EXPECT_EQ(c.delivered + c.dropped, c.read);
  EXPECT_EQ(c.delivered, got);
  EXPECT_LE(c.mostQueued, 4u);
}

TEST(FrameFeed, ContinuousSequencesAreOneStream) {
  FrameFeed::Parameters p;
  p.continuous = true;
  FrameFeed feed({counting(10, 3), counting(500, 2)}, p);
  std::vector<std::int64_t> indices;
  std::vector<double> times;
  while (auto a = feed.next()) {
    indices.push_back(a->frame.index);
    times.push_back(a->frame.timestampS);
  }
  EXPECT_EQ(indices, (std::vector<std::int64_t>{10, 11, 12, 13, 14}));
  ASSERT_EQ(times.size(), 5u);
  EXPECT_NEAR(times[3] - times[2], 1.0 / 30.0, 1e-9);  // one period at the join
  EXPECT_NEAR(times[4] - times[3], 1.0 / 30.0, 1e-9);
}

TEST(FrameFeed, FramesPerSequenceAndTotalFramesLimitTheStream) {
  FrameFeed::Parameters p;
  p.framesPerSequence = 4;
  FrameFeed feed({counting(0, 10), counting(0, 2)}, p);
  EXPECT_EQ(drain(feed), (std::vector<std::int64_t>{0, 1, 2, 3, 0, 1}));
  p.framesPerSequence = -1;
  p.totalFrames = 12;
  FrameFeed total({counting(0, 10), counting(0, 10)}, p);
  EXPECT_EQ(drain(total), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 0, 1}));
}

TEST(FrameFeed, ASourceErrorComesAfterTheFramesBeforeIt) {
  FrameFeed feed({counting(0, 10, 6)}, {});
  std::vector<std::int64_t> got;
  try {
    while (auto a = feed.next()) got.push_back(a->frame.index);
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), "counting: frame 6: bad");
  }
  EXPECT_EQ(got, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_FALSE(feed.next());  // said once
}

TEST(FrameFeed, PacedFramesAreNotReleasedBeforeTheirTime) {
  FrameFeed::Parameters p;
  p.paceHz = 200;
  const auto start = FrameFeed::Clock::now();
  FrameFeed feed({counting(0, 21)}, p);
  FrameFeed::Clock::time_point last;
  while (auto a = feed.next()) last = a->arrived;
  // Frame 20 is due 100 ms after the start; a slow machine makes it later,
  // never earlier.
  EXPECT_GE(last - start, std::chrono::milliseconds(100));
}

TEST(FrameFeed, DestroyingAFeedStopsItsReader) {
  FrameFeed::Parameters p;
  p.capacity = 1;
  {
    FrameFeed waiting({counting(0, 1000)}, p);  // the reader blocks on a full queue
    waitFor(waiting, [](const FrameFeed::Counts& c) { return c.queued == 1; });
  }
  p.paceHz = 1;  // the reader waits 1 s per frame
  {
    FrameFeed paced({counting(0, 1000)}, p);
    ASSERT_TRUE(paced.next());
  }
  SUCCEED();  // (a hang here is the failure: ctest's timeout)
}

TEST(FrameFeed, BadParametersAreRefused) {
  FrameFeed::Parameters p;
  p.capacity = 0;
  EXPECT_THROW(FrameFeed({counting(0, 1)}, p), InvalidArgument);
  p.capacity = 1;
  p.paceHz = -1;
  EXPECT_THROW(FrameFeed({counting(0, 1)}, p), InvalidArgument);
}
