// adhuc_node: the engine as a ROS 1 node (docs/ros.md). Subscribes to a depth
// image, an optional registered color image and camera_info, synchronised by
// stamp; publishes per frame every person's id, state, box, 3D centre and
// activity (~people, adhuc_msgs/People), rviz markers (~markers) and an
// annotated image (~image). Frames wait in a bounded queue (~queue_size);
// when the engine is behind, the oldest waiting frame is dropped and counted.
//
// C++17: ROS 1's headers do not compile as C++20 (host/ros1/ros_messages.hpp);
// the engine is behind node_engine.hpp.
#include <adhuc_msgs/People.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "node_engine.hpp"
#include "ros1/message_conversion.hpp"

#ifndef ADHUC_DEFAULT_ACTIVITY_MODEL
#define ADHUC_DEFAULT_ACTIVITY_MODEL ""
#endif

namespace {

using adhuc::node::Engine;
using adhuc::node::FrameOut;
using sensor_msgs::CameraInfoConstPtr;
using sensor_msgs::ImageConstPtr;

struct Parameters {
  std::string depthTopic, colorTopic, cameraInfoTopic;
  int queueSize = 2;
  int subscriberQueueSize = 10;
  bool exactSync = false;
  double syncSlopS = 0.0167;
  adhuc::node::EngineConfig engine;
};

// Every parameter read and checked before anything starts; an error names it.
Parameters readParameters(ros::NodeHandle& pnh) {
  Parameters p;
  pnh.param<std::string>("depth_topic", p.depthTopic, "camera/depth/image_raw");
  pnh.param<std::string>("color_topic", p.colorTopic, "camera/rgb/image_raw");  // none: depth only
  pnh.param<std::string>("camera_info_topic", p.cameraInfoTopic, "camera/depth/camera_info");
  pnh.param("queue_size", p.queueSize, 2);
  pnh.param("subscriber_queue_size", p.subscriberQueueSize, 10);
  std::string sync;
  pnh.param<std::string>("sync", sync, "approximate");
  if (sync != "approximate" && sync != "exact")
    throw std::runtime_error("~sync: approximate or exact, got '" + sync + "'");
  p.exactSync = sync == "exact";
  double slopMs = 16.7;
  pnh.param("sync_slop_ms", slopMs, 16.7);
  std::string model;
  pnh.param<std::string>("model", model, ADHUC_DEFAULT_ACTIVITY_MODEL);
  if (const char* env = std::getenv("ADHUC_ACTIVITY_MODEL"); env && *env && !pnh.hasParam("model"))
    model = env;
  p.engine.modelPath = model;
  pnh.param<std::string>("device", p.engine.device, "auto");
  pnh.param("threads", p.engine.threads, 1);
  pnh.param("window_frames", p.engine.windowFrames, 90);
  pnh.param("forget_unseen", p.engine.forgetUnseen, true);
  pnh.param("publish_image", p.engine.annotatedImage, true);
  pnh.param("warm_up", p.engine.warmUp, true);
  if (p.colorTopic == "none") p.colorTopic.clear();  // depth only
  if (p.depthTopic.empty()) throw std::runtime_error("~depth_topic: needs a topic name");
  if (p.cameraInfoTopic.empty()) throw std::runtime_error("~camera_info_topic: needs a topic name");
  if (p.queueSize < 1 || p.queueSize > 1000)
    throw std::runtime_error("~queue_size: 1 to 1000 frames, got " + std::to_string(p.queueSize));
  if (p.subscriberQueueSize < 2 || p.subscriberQueueSize > 1000)
    throw std::runtime_error("~subscriber_queue_size: 2 to 1000 messages, got " +
                             std::to_string(p.subscriberQueueSize));
  if (!(slopMs > 0 && slopMs <= 1000))
    throw std::runtime_error("~sync_slop_ms: more than 0 and at most 1000, got " + std::to_string(slopMs));
  p.syncSlopS = slopMs / 1000.0;
  return p;
}

struct Pending {
  std::int64_t index = 0;
  adhuc::rosio::ImageMsg depth;
  std::optional<adhuc::rosio::ImageMsg> color;
  adhuc::rosio::CameraInfoMsg info;
  ros::WallTime arrived;
};

class Node {
 public:
  Node(ros::NodeHandle& nh, ros::NodeHandle& pnh, const Parameters& p)
      : p_(p), engine_(p.engine), nh_(nh) {
    people_ = pnh.advertise<adhuc_msgs::People>("people", 10);
    markers_ = pnh.advertise<visualization_msgs::MarkerArray>("markers", 10);
    if (p.engine.annotatedImage) image_ = pnh.advertise<sensor_msgs::Image>("image", 2);
    ROS_INFO("adhuc_node: %s", engine_.describe().c_str());
    if (engine_.warmUpFrames() > 0)
      ROS_INFO("adhuc_node: kernels built on %d simulated frames in %.0f ms, before subscribing",
               engine_.warmUpFrames(), engine_.warmUpMs());
    const auto q = std::uint32_t(p.subscriberQueueSize);
    depthSub_.subscribe(nh, p.depthTopic, q);
    infoSub_.subscribe(nh, p.cameraInfoTopic, q);
    if (!p.colorTopic.empty()) colorSub_.subscribe(nh, p.colorTopic, q);
    depthSub_.registerCallback(&Node::depthArrived, this);
    if (p.exactSync)
      synchronise<message_filters::sync_policies::ExactTime>(exact_);
    else
      synchronise<message_filters::sync_policies::ApproximateTime>(approximate_);
    ROS_INFO("adhuc_node: depth %s, color %s, camera_info %s; at most %d frames waiting",
             depthSub_.getTopic().c_str(), p.colorTopic.empty() ? "none" : colorSub_.getTopic().c_str(),
             infoSub_.getTopic().c_str(), p.queueSize);
    worker_ = std::thread([this] { work(); });
  }

  ~Node() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
    // (stderr: rosconsole may be gone by now)
    std::fprintf(stderr,
                 "adhuc_node: %llu depth images, %llu never paired; %llu frames received, %llu dropped, %llu "
                 "skipped, %llu published\n",
                 (unsigned long long)depthImages_, (unsigned long long)(depthImages_ - received_),
                 (unsigned long long)received_, (unsigned long long)dropped_, (unsigned long long)skipped_,
                 (unsigned long long)published_);
  }

 private:
  template <template <class...> class Policy>
  struct Sync {
    using Depth = message_filters::Synchronizer<Policy<sensor_msgs::Image, sensor_msgs::CameraInfo>>;
    using Color = message_filters::Synchronizer<Policy<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::CameraInfo>>;
    std::optional<Depth> depthOnly;
    std::optional<Color> withColor;
  };

  // Depth and camera_info (and color) with equal stamps (exact), or the
  // nearest within ~sync_slop_ms (approximate: a frame goes out when the
  // next one's messages show that no nearer match is coming).
  template <template <class...> class Policy>
  void synchronise(Sync<Policy>& s) {
    using DP = Policy<sensor_msgs::Image, sensor_msgs::CameraInfo>;
    using CP = Policy<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::CameraInfo>;
    if (p_.colorTopic.empty()) {
      s.depthOnly.emplace(DP(std::uint32_t(p_.subscriberQueueSize)), depthSub_, infoSub_);
      if constexpr (std::is_same_v<DP, message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::CameraInfo>>)
        s.depthOnly->setMaxIntervalDuration(ros::Duration(p_.syncSlopS));
      s.depthOnly->registerCallback(&Node::arriveDepthOnly, this);
    } else {
      s.withColor.emplace(CP(std::uint32_t(p_.subscriberQueueSize)), depthSub_, colorSub_, infoSub_);
      if constexpr (std::is_same_v<CP, message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::CameraInfo>>)
        s.withColor->setMaxIntervalDuration(ros::Duration(p_.syncSlopS));
      s.withColor->registerCallback(&Node::arrive, this);
    }
  }

  // Every depth image that reached the node, paired or not (the difference
  // to received_ is what the synchronizer could not pair, or still holds).
  void depthArrived(const ImageConstPtr&) {
    std::lock_guard<std::mutex> lock(m_);
    ++depthImages_;
  }

  void arriveDepthOnly(const ImageConstPtr& d, const CameraInfoConstPtr& i) { arrive(d, nullptr, i); }

  // A synchronised frame: queued, or the oldest queued one dropped for it.
  void arrive(const ImageConstPtr& d, const ImageConstPtr& c, const CameraInfoConstPtr& i) {
    Pending f;
    f.arrived = ros::WallTime::now();
    f.depth = adhuc::rosio::fromMessage(*d);
    if (c) f.color = adhuc::rosio::fromMessage(*c);
    f.info = adhuc::rosio::fromMessage(*i);
    {
      std::lock_guard<std::mutex> lock(m_);
      f.index = std::int64_t(received_++);
      if (int(queue_.size()) >= p_.queueSize) {
        queue_.pop_front();
        ++dropped_;
      }
      queue_.push_back(std::move(f));
    }
    cv_.notify_one();
  }

  void work() {
    for (;;) {
      Pending f;
      {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
        if (queue_.empty()) break;  // stopping
        f = std::move(queue_.front());
        queue_.pop_front();
      }
      arrivals_.push_back(f.arrived);
      try {
        publish(engine_.push(f.index, f.depth, f.color ? &*f.color : nullptr, f.info));
      } catch (const adhuc::node::InputError& e) {
        forgetLost();
        ROS_WARN_THROTTLE(5, "adhuc_node: frame %lld skipped: %s", (long long)f.index, e.what());
      } catch (const std::exception& e) {  // the device, memory, drawing: logged, counted, on
        forgetLost();
        ROS_ERROR_THROTTLE(5, "adhuc_node: frame %lld failed: %s", (long long)f.index, e.what());
      }
    }
    try {
      publish(engine_.flush());
    } catch (const std::exception& e) {
      ROS_ERROR("adhuc_node: %s", e.what());
    }
  }

  // After a failed frame: its arrival, and those of the frames the engine
  // lost if it started again (threads = 2), forgotten and counted as skipped.
  void forgetLost() {
    while (arrivals_.size() > engine_.framesInFlight()) {
      arrivals_.pop_back();
      ++skipped_;
    }
  }

  void publish(const std::optional<FrameOut>& r) {
    if (!r) return;
    const ros::WallTime arrived = arrivals_.front();
    arrivals_.pop_front();
    adhuc_msgs::People msg;
    msg.header.stamp = adhuc::rosio::rosTime(r->stamp);
    msg.header.frame_id = r->frameId;
    msg.frame = r->frame;
    msg.activities = engine_.activities();
    for (const auto& q : r->people) {
      adhuc_msgs::Person m;
      m.id = q.id;
      m.state = q.state;
      m.in_view = q.inView;
      m.box_x = q.box[0], m.box_y = q.box[1], m.box_width = q.box[2], m.box_height = q.box[3];
      m.center.x = q.center[0], m.center.y = q.center[1], m.center.z = q.center[2];
      m.activity = q.activity;
      m.scores = q.scores;
      m.window_features = q.windowFeatures;
      m.window_fill = q.windowFill;
      msg.people.push_back(m);
    }
    {
      std::lock_guard<std::mutex> lock(m_);
      msg.frames_received = received_;
      msg.frames_dropped = dropped_;
    }
    msg.frames_skipped = skipped_;
    msg.process_ms = r->processMs;
    msg.latency_ms = (ros::WallTime::now() - arrived).toSec() * 1000.0;
    people_.publish(msg);
    markers_.publish(markers(msg));
    if (r->annotated) image_.publish(adhuc::rosio::toMessage(*r->annotated));
    ++published_;
  }

  // A cylinder at each person in view and their id and activity above it.
  static visualization_msgs::MarkerArray markers(const adhuc_msgs::People& people) {
    visualization_msgs::MarkerArray out;
    visualization_msgs::Marker clear;
    clear.header = people.header;
    clear.action = visualization_msgs::Marker::DELETEALL;
    out.markers.push_back(clear);
    for (const auto& p : people.people) {
      if (!p.in_view) continue;
      visualization_msgs::Marker body;
      body.header = people.header;
      body.ns = "adhuc_people";
      body.id = p.id;
      body.type = visualization_msgs::Marker::CYLINDER;
      body.pose.position = p.center;
      body.pose.orientation.x = -0.7071068;  // the cylinder's axis along the optical frame's y (down)
      body.pose.orientation.w = 0.7071068;
      body.scale.x = body.scale.y = 0.5;
      body.scale.z = 1.7;
      body.color.r = float((p.id * 97) % 255) / 255.0f;
      body.color.g = float((p.id * 57 + 80) % 255) / 255.0f;
      body.color.b = float((p.id * 151 + 40) % 255) / 255.0f;
      body.color.a = 0.5f;
      out.markers.push_back(body);
      visualization_msgs::Marker text = body;
      text.ns = "adhuc_activities";
      text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
      text.pose.position.y -= 1.0;  // above the head (y is down)
      text.pose.orientation = geometry_msgs::Quaternion();
      text.pose.orientation.w = 1;
      text.scale.x = text.scale.y = 0;
      text.scale.z = 0.2;
      text.color.a = 1.0f;
      text.text = "#" + std::to_string(p.id) + " " + (p.activity.empty() ? "..." : p.activity);
      out.markers.push_back(text);
    }
    return out;
  }

  Parameters p_;
  Engine engine_;
  ros::NodeHandle nh_;
  ros::Publisher people_, markers_, image_;
  message_filters::Subscriber<sensor_msgs::Image> depthSub_, colorSub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> infoSub_;
  Sync<message_filters::sync_policies::ExactTime> exact_;
  Sync<message_filters::sync_policies::ApproximateTime> approximate_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Pending> queue_;
  bool stop_ = false;
  std::uint64_t depthImages_ = 0, received_ = 0, dropped_ = 0, skipped_ = 0, published_ = 0;
  std::deque<ros::WallTime> arrivals_;  // the worker's frames in the engine
  std::thread worker_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "adhuc_node");
  ros::NodeHandle nh, pnh("~");
  std::optional<Node> node;
  try {
    node.emplace(nh, pnh, readParameters(pnh));
  } catch (const std::exception& e) {
    ROS_FATAL("adhuc_node: %s", e.what());
    std::fprintf(stderr, "adhuc_node: %s\n", e.what());
    return 64;
  }
  ros::spin();
  node.reset();
  return 0;
}
