// Segmentation against what touches people (docs/localization.md "Contact
// cases"): the simulator's contact cases, a player in front of, behind,
// beside and leaning on a desk, in front of, behind and beside a screen,
// beside and behind another player; each frame judged by what the pixels of
// every report show (the simulator's object labels), so that one person is
// one report.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>

#include "adhuc/localization/localizer.hpp"
#include "adhuc/sources/simulator.hpp"

using namespace adhuc;
using namespace adhuc::localization;

namespace {

struct Judged {
  int frames = 0;     // frames judged (each person of the case at least 30% visible)
  int missed = 0;     // a person of the case owning no report
  int split = 0;      // a person of the case in two reports (each at least 20% theirs)
  int objects = 0;    // a report owned by furniture or a screen within 1 m of the player
  int merged = 0;     // one report at least 25% each of two people
  std::string worst;  // the first failing frame, said
  int failing() const { return missed + split + objects + merged; }
};

std::ostream& operator<<(std::ostream& o, const Judged& j) {
  return o << j.frames << " frames: missed " << j.missed << ", split " << j.split
           << ", object reports " << j.objects << ", merged " << j.merged
           << (j.worst.empty() ? "" : "; first: " + j.worst);
}

// What each report's points show: label -> points (sim::ObjectLabel or a
// person index).
std::map<int, int> shares(const Candidate& c, const OrganizedCloud& cloud,
                          const Image<std::int8_t>& labels) {
  std::map<int, int> out;
  for (int i : c.points) {
    const int u = i % cloud.width, v = i / cloud.width;
    ++out[labels.at(u * cloud.step, v * cloud.step)];
  }
  return out;
}

int ownerOf(const std::map<int, int>& s) {
  int best = 0, owner = sim::kRoom;
  for (const auto& [label, n] : s)
    if (n > best) best = n, owner = label;
  return owner;
}

// Judges one frame's reports for the people of the case (player 0, and for
// a person case player 1).
void judgeFrame(const RgbdFrame& frame, const LocalizationResult& r,
                const Image<std::int8_t>& labels, const std::vector<int>& people, Judged& j) {
  const PersonTruth* first = nullptr;
  for (int q : people) {
    bool seen = false;
    for (const auto& t : *frame.truth)
      if (t.id == q + 1 && t.visible >= 0.3) seen = true, first = first ? first : &t;
    if (!seen) return;
  }
  ++j.frames;
  std::vector<std::map<int, int>> s;
  for (const auto& c : r.people) s.push_back(shares(c, r.cloud, labels));
  std::ostringstream what;
  const int before = j.failing();
  for (int q : people) {
    int owned = 0, holding = 0;
    for (std::size_t k = 0; k < s.size(); ++k) {
      owned += ownerOf(s[k]) == q;
      holding += s[k].count(q) && s[k].at(q) >= 0.2 * double(r.people[k].points.size());
    }
    if (owned == 0) ++j.missed, what << "player " << q + 1 << " missed; ";
    if (holding >= 2) ++j.split, what << "player " << q + 1 << " split in " << holding << "; ";
  }
  for (std::size_t k = 0; k < s.size(); ++k) {
    // The object the player touches (not a screen across the room).
    const int owner = ownerOf(s[k]);
    const auto& c = r.people[k].centroid;
    const bool near = std::hypot(c[0] - first->center[0], c[2] - first->center[2]) < 1.0;
    if (near && (owner == sim::kFurniture || owner == sim::kScreen))
      ++j.objects, what << sim::objectLabelName(owner) << " reported as a person; ";
    int heavy = 0;
    for (const auto& [label, n] : s[k])
      heavy += label >= 0 && n >= 0.25 * double(r.people[k].points.size());
    if (heavy >= 2) ++j.merged, what << "two people in one report; ";
  }
  if (j.failing() > before && j.worst.empty())
    j.worst = "frame " + std::to_string(frame.index) + ": " + what.str();
}

Judged judge(sim::Contact contact, std::uint64_t seed, int frames, bool depthOnly,
             const Localizer::Parameters& parameters = {}) {
  sim::SimConfig config = sim::SimConfig::preset("paper");
  config.contact = contact;
  sim::SceneSimulator scene(config, seed);
  Localizer localizer(parameters);
  std::vector<int> people = {0};
  if (contact == sim::Contact::BesidePerson || contact == sim::Contact::BehindPerson)
    people.push_back(1);
  Judged j;
  for (int f = 0; f < frames; ++f) {
    auto frame = scene.next();
    if (!frame) break;
    if (depthOnly) frame->color = {};
    const LocalizationResult r = localizer.localize(*frame);
    judgeFrame(*frame, r, scene.objectLabels(), people, j);
  }
  return j;
}

}  // namespace

// A measurement over many frames and seeds, printed; not part of the suite
// (ADHUC_CONTACT_MEASURE=FRAMES,SEEDS[,off] to run it; "off": without the
// contact slices and the fragment rule).
TEST(ContactMeasure, PrintsEachCase) {
  const char* env = std::getenv("ADHUC_CONTACT_MEASURE");
  if (!env) GTEST_SKIP() << "set ADHUC_CONTACT_MEASURE=FRAMES,SEEDS[,off]";
  int frames = 150, seeds = 3;
  std::sscanf(env, "%d,%d", &frames, &seeds);
  Localizer::Parameters parameters;
  if (std::string(env).ends_with(",off"))
    parameters.contactSlices = 0, parameters.fragmentShare = 0;
  for (bool depthOnly : {false, true})
    for (const auto& name : sim::contactNames()) {
      Judged all;
      for (int s = 1; s <= seeds; ++s) {
        const Judged j =
            judge(sim::contactFromName(name), std::uint64_t(s), frames, depthOnly, parameters);
        all.frames += j.frames, all.missed += j.missed, all.split += j.split;
        all.objects += j.objects, all.merged += j.merged;
        if (all.worst.empty() && !j.worst.empty())
          all.worst = "seed " + std::to_string(s) + " " + j.worst;
      }
      std::cout << (depthOnly ? "depth only " : "color      ") << name << ": " << all << "\n";
    }
}

// One case in one mode: the first 45 frames of seed 1 (a second of standing,
// then the first round's activity coming in), every frame one person one
// report.
struct ContactCase {
  std::string name;
  bool depthOnly = false;
};

void PrintTo(const ContactCase& c, std::ostream* os) {
  *os << c.name << (c.depthOnly ? ", depth only" : ", color");
}

class Contact : public ::testing::TestWithParam<ContactCase> {};

TEST_P(Contact, OnePersonIsOneReport) {
  const ContactCase& c = GetParam();
  const Judged j = judge(sim::contactFromName(c.name), 1, 45, c.depthOnly);
  EXPECT_GE(j.frames, 30) << j;
  EXPECT_EQ(j.failing(), 0) << j;
}

std::string caseName(const ::testing::TestParamInfo<ContactCase>& i) {
  std::string n = i.param.name + (i.param.depthOnly ? "_depth_only" : "_color");
  for (char& ch : n)
    if (ch == '-') ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(
    Met, Contact,
    ::testing::Values(ContactCase{"beside-desk", false}, ContactCase{"beside-desk", true},
                      ContactCase{"leaning-on-desk", false}, ContactCase{"leaning-on-desk", true},
                      ContactCase{"behind-desk", true}, ContactCase{"in-front-of-screen", true},
                      ContactCase{"beside-screen", false}, ContactCase{"beside-person", false},
                      ContactCase{"beside-person", true}, ContactCase{"behind-person", false},
                      ContactCase{"behind-person", true}),
    caseName);

// Not met yet (docs/localization.md "Contact cases" gives each figure): the
// color rejector refuses a player with a desk right behind or in front
// (in-front-of-desk, behind-desk), and a player whose body a screen hides
// from the hips to the shoulders is found in pieces (behind-screen). Run
// them with --gtest_also_run_disabled_tests.
INSTANTIATE_TEST_SUITE_P(
    DISABLED_Unmet, Contact,
    ::testing::Values(ContactCase{"in-front-of-desk", false}, ContactCase{"in-front-of-desk", true},
                      ContactCase{"behind-desk", false}, ContactCase{"in-front-of-screen", false},
                      ContactCase{"behind-screen", false}, ContactCase{"behind-screen", true},
                      ContactCase{"beside-screen", true}),
    caseName);

TEST(Simulator, ContactCasesPutTheirObjectAgainstThePlayer) {
  for (const auto& name : sim::contactNames()) {
    SCOPED_TRACE(name);
    sim::SimConfig config = sim::SimConfig::preset("paper");
    config.contact = sim::contactFromName(name);
    EXPECT_STREQ(sim::contactName(config.contact), name.c_str());
    sim::SceneSimulator scene(config, 1);
    const auto frame = scene.next();
    const auto& labels = scene.objectLabels();
    const PersonTruth* p = nullptr;
    for (const auto& t : *frame->truth) p = t.id == 1 ? &t : p;
    ASSERT_NE(p, nullptr);
    // Within the player's box grown by a fifth of its height: the object
    // (furniture or a screen) or, in a person case, the second player.
    const bool person = name.ends_with("person");
    const int grow = p->box.height / 5;
    int touching = 0;
    for (int y = std::max(0, p->box.y - grow);
         y < std::min(labels.height(), p->box.y + p->box.height + grow); ++y)
      for (int x = std::max(0, p->box.x - grow);
           x < std::min(labels.width(), p->box.x + p->box.width + grow); ++x) {
        const int l = labels.at(x, y);
        touching += person ? l == 1 : (l == sim::kFurniture || l == sim::kScreen);
      }
    EXPECT_GT(touching, 200);
  }
  // The contact preset goes through the cases by seed.
  sim::SimConfig bySeed = sim::SimConfig::preset("contact");
  EXPECT_EQ(bySeed.contact, sim::Contact::BySeed);
  EXPECT_THROW(sim::contactFromName("on-the-roof"), InvalidArgument);
  sim::SimConfig one = sim::SimConfig::preset("paper");
  one.contact = sim::Contact::BesidePerson;
  one.players = 1;
  EXPECT_THROW(sim::SceneSimulator(one, 1), InvalidArgument);
}
