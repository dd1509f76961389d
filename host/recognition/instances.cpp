#include "adhuc/recognition/instances.hpp"

#include <cmath>
#include <map>

#include "adhuc/backend.hpp"
#include "adhuc/evaluation/tracking_metrics.hpp"
#include "adhuc/sources/armi_dataset.hpp"

namespace adhuc::recognition {

std::vector<Instance> collectInstances(Backend& backend, FrameSource& source,
                                       const std::string& sequence,
                                       std::optional<armi::Split> split,
                                       const PipelineParameters& parameters,
                                       std::int64_t maxFrames, CollectionStats& stats,
                                       const std::function<void(const RgbdFrame&)>& onFrame) {
  PipelineParameters pp = parameters;
  pp.extractFeatures = true;
  Pipeline pipeline(backend, pp);
  struct TrackFeature {
    Instance::Place place;
    std::vector<std::uint16_t> descriptor;
    int channel;
  };
  std::map<int, std::vector<TrackFeature>> byTrack;
  // (person, frame) -> tracks matched in that frame; person -> frames in view.
  std::map<std::pair<int, std::int64_t>, std::vector<int>> matched;
  std::map<int, std::vector<std::int64_t>> inView;
  std::vector<std::uint16_t> q(static_cast<std::size_t>(description::kDescriptorLength));
  std::int64_t lastFrame = -1;
  bool ended = false;  // the source ran out (not stopped at maxFrames)
  for (std::int64_t n = 0; maxFrames < 0 || n < maxFrames; ++n) {
    auto f = source.next();
    if (!f) {
      ended = true;
      break;
    }
    if (onFrame) onFrame(*f);
    lastFrame = f->index;
    const FrameResult r = pipeline.process(*f);
    const auto& regions = r.regions;
    const auto& feats = r.features;
    stats.pipelineMs += r.ms.totalMs();
    ++stats.frames;
    stats.features += std::int64_t(feats.size());
    for (const auto& ft : feats) {
      for (std::size_t k = 0; k < q.size(); ++k) q[k] = quantizeDescriptorValue(ft.descriptor[k]);
      byTrack[ft.person].push_back({{ft.frame, ft.x, ft.y}, q, ft.channel});
    }
    if (f->truth)
      for (const auto& p : *f->truth) {
        inView[p.id].push_back(f->index);
        auto& m = matched[{p.id, f->index}];
        for (const auto& r : regions)
          if (evaluation::armiMatch(p, r)) m.push_back(r.id);
      }
  }
  std::vector<Instance> out;
  const armi::SequenceLabels* labels = source.activityLabels();
  if (!labels) return out;
  for (const auto& person : labels->people)
    for (const auto& seg : person.segments) {
      // A segment the run stopped before (maxFrames) is no instance of it: its
      // features would come out later. At the end of the source no later frame
      // exists and the last latencyFrames() frames never get features (a
      // temporal filter needs the frames after), so a segment ending there is
      // an instance with the features its earlier frames have (UTD-MHAD's
      // segments are whole sequences).
      if (seg.end > (ended ? lastFrame : lastFrame - pipeline.latencyFrames())) continue;
      Instance in;
      in.sequence = sequence;
      in.split = split;
      in.person = person.id;
      in.activity = seg.activity;
      in.start = seg.start;
      in.end = seg.end;
      std::map<int, int> votes;
      int frames = 0;
      for (const std::int64_t t : inView[person.id]) {
        if (t < seg.start || t > seg.end) continue;
        ++frames;
        for (const int track : matched[{person.id, t}]) ++votes[track];
      }
      int best = -1, bestVotes = 0;
      for (const auto& [track, v] : votes)
        if (v > bestVotes) best = track, bestVotes = v;
      if (best >= 0 && 2 * bestVotes > frames) {
        in.track = best;
        for (const auto& tf : byTrack[best])
          if (tf.place.frame >= seg.start && tf.place.frame <= seg.end) {
            in.descriptors.addQuantized(tf.descriptor);
            in.channels.push_back(tf.channel);
            in.places.push_back(tf.place);
          }
      }
      out.push_back(std::move(in));
    }
  return out;
}

}  // namespace adhuc::recognition
