#include "server/working_memory.h"

#include <cmath>
#include <cstdio>
#include <random>

namespace engram::server {

bool NeedsRecognition(const TrackedObject& object, uint64_t generation,
                      const RefreshParams& params) {
  if (!object.recognition || object.recognised_generation != generation) {
    return true;
  }
  const Eigen::Isometry3d& a = object.recognised_pose;
  const Eigen::Isometry3d& b = object.box.pose;
  if ((a.translation() - b.translation()).norm() > params.min_move) {
    return true;
  }
  const Eigen::AngleAxisd turn(a.linear().transpose() * b.linear());
  if (std::abs(turn.angle()) * 180.0 / M_PI > params.min_turn_deg) return true;
  const double before = static_cast<double>(object.recognised_points);
  const double now = static_cast<double>(object.view.size());
  return std::abs(now - before) >
         params.min_points_change * std::max(before, 1.0);
}

std::string WorkingMemory::NewProcessEpoch() {
  std::random_device device;
  const uint64_t random = (static_cast<uint64_t>(device()) << 32) ^ device();
  const auto start = std::chrono::duration_cast<std::chrono::seconds>(
      std::chrono::system_clock::now().time_since_epoch());
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%08llx%016llx",
                static_cast<unsigned long long>(start.count() & 0xffffffffu),
                static_cast<unsigned long long>(random));
  return buf;
}

std::shared_ptr<RobotMemory> WorkingMemory::GetOrCreate(
    const std::string& robot) {
  const std::chrono::steady_clock::time_point now = clock_();
  std::lock_guard<std::mutex> lock(mu_);
  if (forget_after_.count() > 0) {
    for (auto it = robots_.begin(); it != robots_.end();) {
      if (it->first != robot && now - it->second.last_scene > forget_after_) {
        it = robots_.erase(it);
      } else {
        ++it;
      }
    }
  }
  Entry& e = robots_[robot];
  if (!e.memory) {
    e.memory = std::make_shared<RobotMemory>(
        tracker_params_, epoch_ + "." + std::to_string(++made_));
  }
  e.last_scene = now;
  return e.memory;
}

std::shared_ptr<RobotMemory> WorkingMemory::Find(
    const std::string& robot) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = robots_.find(robot);
  return it == robots_.end() ? nullptr : it->second.memory;
}

std::vector<std::string> WorkingMemory::Robots() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> out;
  for (const auto& [name, memory] : robots_) out.push_back(name);
  return out;
}

}  // namespace engram::server
