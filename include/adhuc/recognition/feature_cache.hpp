#pragma once
// A feature cache (docs/cluster.md): the instances of each sequence, as
// recognition collects them (its people found and tracked, their HOG3D
// descriptors with the frame and pixel of each), kept in one file per
// sequence so that training, evaluation and Table I read them instead of
// running the pipeline again, and so that extraction can be shared out over
// processes or a batch scheduler's job array and resumed after a kill.
//
// One cache folder holds one collection: one representation with one set of
// parameters, made by one build of the engine. Its `cache.json` says which
// (the CollectionKey); a folder made with anything else is refused, naming
// what differs, never mixed. Each sequence's file records the identity of
// the input it was made from (SequenceOpener::identity) and is refused when
// the input has changed since. Files are written whole or not at all
// (writeFileAtomically), so a killed job leaves only finished sequences.
//
// The descriptors are stored as recognition keeps them (quantized to 16
// bits, DescriptorMatrix), so a model trained from the cache is byte for
// byte the model trained from the source.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/pipeline.hpp"
#include "adhuc/recognition/instances.hpp"
#include "adhuc/sources/open.hpp"

namespace adhuc::recognition {

// 16 hex digits naming the engine's sources: a digest of every library
// source, header, kernel and embedded model this build was made from, and
// its version. Two builds from the same sources agree; the compiler and
// its flags are not in it.
std::string engineFingerprint();

// What decides a collection's instances besides its input.
struct CollectionKey {
  std::string representation;  // features::representationName
  // Every parameter of the collection as canonical JSON: the localizer and
  // its models' fingerprints, the tracker, the feature stage.
  std::string parameters;
  std::int64_t maxFrames = -1;  // per sequence; -1: all
  std::string engine;           // engineFingerprint()
};
// `collection`: the pipeline parameters instances are collected with
// (collectionParameters in training.hpp): its representation and localizer set.
CollectionKey collectionKey(const PipelineParameters& collection, std::int64_t maxFrames);

// A sequence is found by its name (a file or folder by its absolute path),
// so one input named two ways is one cache file.

// One sequence's collection as cached.
struct CachedSequence {
  std::vector<Instance> instances;
  CollectionStats stats;  // as measured when it was extracted
};

class FeatureCache {
 public:
  // Opens the cache folder `dir` for `key`, creating it and its cache.json
  // if needed. DataError naming the folder and the field if it holds a cache
  // of another collection (representation, parameters, frames or engine), or
  // its cache.json is not one; Error if it cannot be made.
  FeatureCache(std::filesystem::path dir, CollectionKey key);
  const std::filesystem::path& folder() const noexcept { return dir_; }
  const CollectionKey& key() const noexcept { return key_; }

  // The file holding `sequence`'s collection: a readable stem of its name
  // and a digest of the whole name (names may hold '/' and ':').
  std::filesystem::path fileFor(const SequenceOpener& sequence) const;
  // The cached collection of `sequence`, or nothing if it has none yet.
  // DataError naming the file: damaged, for another sequence, or made from
  // an input whose identity has changed since. InvalidArgument for an input
  // without identity (a live sensor).
  std::optional<CachedSequence> load(const SequenceOpener& sequence) const;
  // Writes `sequence`'s collection atomically.
  void store(const SequenceOpener& sequence, const CachedSequence& collection) const;

 private:
  std::filesystem::path dir_;
  CollectionKey key_;
  std::string keyDigest_;  // of cache.json's fields: each sequence file records it
};

// Sequence `i` belongs to shard `index` of `count` when i % count == index:
// the same share whatever runs it, and every sequence in exactly one shard.
// InvalidArgument unless 0 <= index < count.
std::vector<SequenceOpener> shardOf(const std::vector<SequenceOpener>& sequences,
                                    std::size_t index, std::size_t count);

}  // namespace adhuc::recognition
