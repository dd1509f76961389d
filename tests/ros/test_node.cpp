// adhuc_node under a real rosmaster on loopback (a free port per run), fed
// by `rosbag play` of bags the project wrote: what it publishes equals
// `adhuc run` on the same bag; two nodes in two namespaces do not cross;
// bad frames are skipped and counted; bad parameters stop it at start.
// C++17 (host/ros1/ros_messages.hpp says why); no engine headers.
#include <adhuc_msgs/People.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <visualization_msgs/MarkerArray.h>
#include <xmlrpcpp/XmlRpc.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

namespace {

namespace fs = std::filesystem;

// A child process, its output in a log file; interrupted, then killed, when
// it goes out of scope.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const fs::path& log) : log_(log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1), ::dup2(fd, 2);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      std::_Exit(127);
    }
  }
  ~Child() { stop(); }
  // The exit status, waiting at most `timeout`; -1 if still running.
  int wait(std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (pid_ > 0) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (std::chrono::steady_clock::now() > end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }
  bool running() {
    if (pid_ <= 0) return false;
    if (::waitpid(pid_, nullptr, WNOHANG) != pid_) return true;
    pid_ = -1;  // exited and reaped: nothing left to stop
    return false;
  }
  pid_t pid() const { return pid_; }
  int stop() {
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGINT);
    int rc = wait(std::chrono::seconds(20));
    if (rc < 0) {
      ::kill(pid_, SIGKILL);
      rc = wait(std::chrono::seconds(5));
    }
    return rc;
  }
  std::string output() const {
    std::ifstream in(log_);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

 private:
  pid_t pid_ = -1;
  fs::path log_;
};

int run(const std::string& command) { return std::system(command.c_str()); }

// The process id of the ROS master answering on a loopback port (its
// getPid), or -1 while none answers.
int masterPid(int port) {
  XmlRpc::XmlRpcClient client("127.0.0.1", port, "/");
  XmlRpc::XmlRpcValue args, result;
  args[0] = std::string("/adhuc_node_test");
  const bool ok = client.execute("getPid", args, result);
  client.close();
  if (!ok || result.getType() != XmlRpc::XmlRpcValue::TypeArray || result.size() < 3 ||
      result[2].getType() != XmlRpc::XmlRpcValue::TypeInt)
    return -1;
  return int(result[2]);
}

int freePort() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  const int port = ntohs(a.sin_port);
  ::close(s);
  return port;
}

const std::string kCli = ADHUC_CLI_PATH;
const std::string kNode = ADHUC_NODE_PATH;

// One rosmaster for the whole suite, and this process a ROS node.
class RosGraph : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("adhuc_ros_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::setenv("ROS_HOME", (dir_ / "ros_home").c_str(), 1);
    ::setenv("ROS_LOG_DIR", (dir_ / "ros_log").c_str(), 1);
    // Two suites started at once (ctest -j) can be handed the same free
    // port: the second master then fails to bind while its suite talks to
    // the first one's, and the two test nodes of one name shut each other
    // down. So the master must answer with this suite's own child's pid; if
    // not, another port.
    int port = 0;
    for (int attempt = 0; attempt < 5 && !master_; ++attempt) {
      port = freePort();
      auto* m = new Child({"rosmaster", "--core", "-p", std::to_string(port)}, dir_ / "master.log");
      const pid_t own = m->pid();
      int answered = -1;
      for (int i = 0; i < 400 && answered < 0 && m->running(); ++i) {
        answered = masterPid(port);
        if (answered < 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      if (answered == own) {
        master_ = m;
      } else {
        delete m;
      }
    }
    ASSERT_NE(master_, nullptr) << "no rosmaster of this suite's own came up on a free port";
    const std::string uri = "http://127.0.0.1:" + std::to_string(port);
    ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
    int argc = 1;
    char name[] = "adhuc_node_test";
    char* argv[] = {name, nullptr};
    ros::init(argc, argv, "adhuc_node_test", ros::init_options::NoSigintHandler);
    for (int i = 0; i < 200 && !ros::master::check(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(ros::master::check()) << master_->output();
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
  }
  static void TearDownTestSuite() {
    spinner_->stop();
    delete spinner_;
    ros::shutdown();
    delete master_;
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static fs::path dir_;
  static Child* master_;
  static ros::AsyncSpinner* spinner_;
};
fs::path RosGraph::dir_;
Child* RosGraph::master_ = nullptr;
ros::AsyncSpinner* RosGraph::spinner_ = nullptr;

// What a topic of People brought, by frame.
struct Collected {
  std::mutex m;
  std::map<std::int64_t, adhuc_msgs::People> frames;
  void add(const adhuc_msgs::People::ConstPtr& p) {
    std::lock_guard<std::mutex> lock(m);
    frames[p->frame] = *p;
  }
  std::size_t size() {
    std::lock_guard<std::mutex> lock(m);
    return frames.size();
  }
};

std::vector<nlohmann::json> runLines(const fs::path& jsonLines) {
  std::vector<nlohmann::json> out;
  std::ifstream in(jsonLines);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  return out;
}

// Every frame the node published equals adhuc run's line of that frame:
// the people in view, in order, with the same ids, boxes, labels and scores.
// played: the stamps of the depth images the bag sent, in order; the node's
// frame k must be the bag's frame k (a message lost on the way shifts every
// later frame, which would show as boxes and scores one frame off).
void expectSameAsRun(Collected& node, const std::vector<nlohmann::json>& lines, const std::vector<ros::Time>& played,
                     const std::string& ns) {
  std::lock_guard<std::mutex> lock(node.m);
  std::size_t labelled = 0;
  for (const auto& [frame, msg] : node.frames) {
    SCOPED_TRACE(ns + " frame " + std::to_string(frame));
    ASSERT_LT(std::size_t(frame), lines.size());
    ASSERT_LT(std::size_t(frame), played.size());
    ASSERT_EQ(msg.header.stamp, played[std::size_t(frame)])
        << "the node's frame is not the bag's frame of that number: a message was lost before pairing";
    const nlohmann::json& line = lines[std::size_t(frame)];
    ASSERT_EQ(line["frame"].get<std::int64_t>(), frame);
    std::vector<const adhuc_msgs::Person*> inView;
    for (const auto& p : msg.people)
      if (p.in_view) inView.push_back(&p);
    ASSERT_EQ(inView.size(), line["people"].size());
    for (std::size_t k = 0; k < inView.size(); ++k) {
      const adhuc_msgs::Person& p = *inView[k];
      const nlohmann::json& q = line["people"][k];
      EXPECT_EQ(p.id, q["id"].get<int>());
      EXPECT_EQ(std::vector<int>({p.box_x, p.box_y, p.box_width, p.box_height}),
                q["box"].get<std::vector<int>>());
      EXPECT_EQ(p.activity, q["activity"].is_null() ? "" : q["activity"].get<std::string>());
      if (!p.activity.empty()) ++labelled;
      if (q.contains("scores")) {
        for (std::size_t a = 0; a < msg.activities.size(); ++a) {
          EXPECT_EQ(p.scores.at(a), q["scores"][msg.activities[a]].get<double>());
        }
      }
    }
  }
  EXPECT_GT(labelled, 50u) << ns << ": too few labelled people for the comparison to mean much";
}

// The stamps of a bag's depth images in recorded order: what `rosbag play`
// sends, read from the file itself (a subscriber of the test's own could
// miss some on a loaded machine and blame the node).
std::vector<ros::Time> depthStamps(const fs::path& bag) {
  rosbag::Bag file(bag.string(), rosbag::bagmode::Read);
  std::vector<ros::Time> out;
  for (const rosbag::MessageInstance& m : rosbag::View(file, rosbag::TopicQuery("/camera/depth/image_raw")))
    out.push_back(m.instantiate<sensor_msgs::Image>()->header.stamp);
  return out;
}

// --queue: the player's outgoing queue per subscriber holds the whole bag
// (the default, 100, drops the oldest when a subscriber reads slowly).
std::vector<std::string> play(const fs::path& bag, const std::string& ns) {
  std::vector<std::string> argv{"rosbag", "play", "-q", "--queue=1000", "--wait-for-subscribers", bag.string()};
  for (const char* t : {"/camera/depth/image_raw", "/camera/rgb/image_raw", "/camera/depth/camera_info"})
    argv.push_back(std::string(t) + ":=/" + ns + t);
  return argv;
}

TEST_F(RosGraph, TwoNodesOnTwoNamespacesPublishWhatAdhucRunSays) {
  const fs::path a = dir_ / "three_players.bag", b = dir_ / "two_players.bag";
  ASSERT_EQ(run(kCli + " sim --seed 3 --players 3 --rounds 1 --bag " + a.string() + " > /dev/null 2>&1"), 0);
  ASSERT_EQ(run(kCli + " sim --seed 4 --players 2 --rounds 1 --bag " + b.string() + " > /dev/null 2>&1"), 0);
  ASSERT_EQ(run(kCli + " run bag:" + a.string() + " --json " + (dir_ / "a.jsonl").string() + " 2>/dev/null"), 0);
  ASSERT_EQ(run(kCli + " run bag:" + b.string() + " --json " + (dir_ / "b.jsonl").string() + " 2>/dev/null"), 0);
  const auto linesA = runLines(dir_ / "a.jsonl"), linesB = runLines(dir_ / "b.jsonl");
  ASSERT_GT(linesA.size(), 100u);

  ros::NodeHandle nh;
  Collected cam1, cam2;
  std::atomic<int> markers{0}, images{0};
  auto s1 = nh.subscribe<adhuc_msgs::People>("/cam1/adhuc_node/people", 1000, &Collected::add, &cam1);
  auto s2 = nh.subscribe<adhuc_msgs::People>("/cam2/adhuc_node/people", 1000, &Collected::add, &cam2);
  auto sm = nh.subscribe<visualization_msgs::MarkerArray>(
      "/cam1/adhuc_node/markers", 10, [&](const visualization_msgs::MarkerArray::ConstPtr&) { ++markers; });
  auto si = nh.subscribe<sensor_msgs::Image>("/cam1/adhuc_node/image", 10,
                                             [&](const sensor_msgs::Image::ConstPtr&) { ++images; });
  const std::vector<ros::Time> played1 = depthStamps(a), played2 = depthStamps(b);
  ASSERT_EQ(played1.size(), linesA.size());
  ASSERT_EQ(played2.size(), linesB.size());
  // Queues that hold the whole bag (the player's, the engine's and the
  // subscribers'): nothing is dropped even on a loaded machine (under ASan
  // beside other tests), so every frame can be compared; cam1 pairs by equal
  // stamps, cam2 by the approximate policy. cam1 builds its kernels on the
  // warm-up's simulated frames first (the default), cam2 on its first frames
  // (~warm_up false): both publish what adhuc run says.
  Child node1({kNode, "__ns:=cam1", "_queue_size:=400", "_subscriber_queue_size:=400", "_sync:=exact",
               "_forget_unseen:=false"},
              dir_ / "node1.log");
  Child node2({kNode, "__ns:=cam2", "_queue_size:=400", "_subscriber_queue_size:=400",
               "_forget_unseen:=false", "_warm_up:=false"},
              dir_ / "node2.log");
  Child play1(play(a, "cam1"), dir_ / "play1.log");
  Child play2(play(b, "cam2"), dir_ / "play2.log");
  EXPECT_EQ(play1.wait(std::chrono::seconds(120)), 0) << play1.output();
  EXPECT_EQ(play2.wait(std::chrono::seconds(120)), 0) << play2.output();
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  while ((cam1.size() < linesA.size() || cam2.size() + 1 < linesB.size()) &&
         std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_TRUE(node1.running()) << node1.output();
  EXPECT_TRUE(node2.running()) << node2.output();
  // Exact pairing: every frame; approximate: every frame but possibly the
  // last, which waits for a next one that never comes.
  EXPECT_EQ(cam1.size(), linesA.size()) << node1.output();
  EXPECT_GE(cam2.size() + 1, linesB.size()) << node2.output();
  expectSameAsRun(cam1, linesA, played1, "cam1");
  expectSameAsRun(cam2, linesB, played2, "cam2");
  {
    std::lock_guard<std::mutex> lock(cam1.m);
    const auto& last = cam1.frames.rbegin()->second;
    EXPECT_EQ(last.frames_dropped, 0u);
    EXPECT_EQ(last.frames_received, linesA.size());
    EXPECT_EQ(last.activities.size(), 6u);
  }
  EXPECT_GT(markers.load(), 0);
  EXPECT_GT(images.load(), 0);
  EXPECT_EQ(node1.stop(), 0);
  EXPECT_NE(node1.output().find("depth images, 0 never paired;"), std::string::npos) << node1.output();
  EXPECT_NE(node1.output().find("0 dropped, 0 skipped"), std::string::npos) << node1.output();
  EXPECT_NE(node1.output().find("kernels built on"), std::string::npos) << node1.output();
  EXPECT_EQ(node2.stop(), 0);
  EXPECT_EQ(node2.output().find("kernels built on"), std::string::npos) << node2.output();
}

sensor_msgs::CameraInfo info(std::uint32_t w, std::uint32_t h, const ros::Time& t) {
  sensor_msgs::CameraInfo c;
  c.header.stamp = t;
  c.width = w, c.height = h;
  c.K = {525, 0, w / 2.0 - 0.5, 0, 525, h / 2.0 - 0.5, 0, 0, 1};
  return c;
}

sensor_msgs::Image depth(std::uint32_t w, std::uint32_t h, const std::string& enc, const ros::Time& t) {
  sensor_msgs::Image m;
  m.header.stamp = t;
  m.width = w, m.height = h, m.encoding = enc, m.step = w * 2;
  m.data.assign(std::size_t(m.step) * h, 0);
  for (std::size_t i = 0; i < m.data.size(); i += 2) m.data[i + 1] = 0x0b;  // about 2.8 m
  return m;
}

TEST_F(RosGraph, BadFramesAreSkippedCountedAndTheNodeGoesOn) {
  ros::NodeHandle nh;
  Collected cam3;
  auto sub = nh.subscribe<adhuc_msgs::People>("/cam3/adhuc_node/people", 100, &Collected::add, &cam3);
  auto pubDepth = nh.advertise<sensor_msgs::Image>("/cam3/camera/depth/image_raw", 10);
  auto pubInfo = nh.advertise<sensor_msgs::CameraInfo>("/cam3/camera/depth/camera_info", 10);
  Child node({kNode, "__ns:=cam3", "_color_topic:=none", "_sync:=exact", "_queue_size:=10",
              "_warm_up:=false"},
             dir_ / "node3.log");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while ((pubDepth.getNumSubscribers() == 0 || pubInfo.getNumSubscribers() == 0 || sub.getNumPublishers() == 0) &&
         std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_GT(pubDepth.getNumSubscribers(), 0u) << node.output();
  ros::Time t(1700000000, 0);
  auto send = [&](const sensor_msgs::Image& d, const sensor_msgs::CameraInfo& i) {
    pubInfo.publish(i);
    pubDepth.publish(d);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  };
  send(depth(640, 480, "yuv422", t), info(640, 480, t));  // an unknown encoding
  t += ros::Duration(0.033);
  send(depth(320, 240, "16UC1", t), info(640, 480, t));  // another size than camera_info
  t += ros::Duration(0.033);
  send(depth(640, 480, "16UC1", t), info(640, 480, t));  // good
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (cam3.size() < 1 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(cam3.size(), 1u) << node.output();
  {
    std::lock_guard<std::mutex> lock(cam3.m);
    const auto& m = cam3.frames.begin()->second;
    EXPECT_EQ(m.frame, 2);
    EXPECT_EQ(m.frames_received, 3u);
    EXPECT_EQ(m.frames_skipped, 2u);
  }
  EXPECT_TRUE(node.running());
  const std::string log = node.output();
  EXPECT_NE(log.find("encoding 'yuv422' is not depth"), std::string::npos) << log;
  EXPECT_EQ(node.stop(), 0);
}

bool advertised(const std::string& topic) {
  ros::master::V_TopicInfo topics;
  ros::master::getTopics(topics);
  for (const auto& t : topics)
    if (t.name == topic) return true;
  return false;
}

TEST_F(RosGraph, TheTwoCameraLaunchFileStartsANodePerNamespace) {
  ::setenv("ROS_PACKAGE_PATH", ADHUC_ROS_PACKAGES, 1);
  Child launch({"roslaunch", "adhuc_ros", "two_cameras.launch", "camera1:=left", "camera2:=right",
                "device:=cpu"},
               dir_ / "launch.log");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (!(advertised("/left/adhuc_node/people") && advertised("/right/adhuc_node/people")) &&
         std::chrono::steady_clock::now() < end && launch.running())
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_TRUE(advertised("/left/adhuc_node/people")) << launch.output();
  EXPECT_TRUE(advertised("/right/adhuc_node/people")) << launch.output();
  EXPECT_TRUE(advertised("/left/adhuc_node/markers")) << launch.output();
  EXPECT_EQ(launch.stop(), 0) << launch.output();
}

TEST_F(RosGraph, BadParametersStopTheNodeAtStartNamingThem) {
  Child queue({kNode, "__ns:=cam4", "_queue_size:=0"}, dir_ / "node4.log");
  EXPECT_EQ(queue.wait(std::chrono::seconds(60)), 64);
  EXPECT_NE(queue.output().find("~queue_size: 1 to 1000 frames, got 0"), std::string::npos) << queue.output();
  Child model({kNode, "__ns:=cam5", "_model:=/nonexistent/model.json"}, dir_ / "node5.log");
  EXPECT_EQ(model.wait(std::chrono::seconds(60)), 64);
  EXPECT_NE(model.output().find("~model: "), std::string::npos) << model.output();
  EXPECT_NE(model.output().find("/nonexistent/model.json"), std::string::npos) << model.output();
}

}  // namespace
