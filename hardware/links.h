#pragma once
// The controller's two ends (capsim-control): the arm (joint states in, joint targets out) and
// the capsule electronics (pose or sensor samples in). Interfaces, so that the control server
// does not know the transport; one UDP implementation each (UdpRobotLink, UdpSensorLink), whose
// channel may be wrapped (fault_injecting_channel.h) by tests.
#include <cstdint>
#include <memory>
#include <string>

#include "controller/control_node.h"
#include "hardware/packet_port.h"
#include "hardware/protocol.h"

namespace capsim::hardware {

enum class Received { kNothing, kData, kBye };

class RobotLink {
 public:
  virtual ~RobotLink() = default;
  // "send your joint states to me": repeated until the arm answers.
  virtual bool SendHello(int dof) = 0;
  virtual bool SendTargets(const JointTargets& targets, double time) = 0;
  // Waits up to timeout_s for a joint state (header and state filled) or the arm's bye.
  virtual Received ReceiveState(double timeout_s, Header* header, JointState* state) = 0;
  virtual const LinkStats& stats() const = 0;
};

class SensorLink {
 public:
  virtual ~SensorLink() = default;
  virtual bool SendHello() = 0;
  // Waits up to timeout_s for a capsule sample (pose or sensor frame; its time in
  // sample->time()) or the capsule side's bye.
  virtual Received ReceiveSample(double timeout_s, controller::CapsuleMessage* sample) = 0;
  virtual const LinkStats& stats() const = 0;
};

class UdpRobotLink : public RobotLink {
 public:
  // channel: a UdpChannel::Connect to the arm (or a wrapper of one).
  UdpRobotLink(std::unique_ptr<DatagramChannel> channel, EventLog* events);
  static std::unique_ptr<UdpRobotLink> Connect(const std::string& host, int port, EventLog* events,
                                               std::string* error);
  bool SendHello(int dof) override;
  bool SendTargets(const JointTargets& targets, double time) override;
  Received ReceiveState(double timeout_s, Header* header, JointState* state) override;
  const LinkStats& stats() const override { return port_.stats(); }

 private:
  PacketPort port_;
};

class UdpSensorLink : public SensorLink {
 public:
  UdpSensorLink(std::unique_ptr<DatagramChannel> channel, EventLog* events);
  static std::unique_ptr<UdpSensorLink> Connect(const std::string& host, int port, EventLog* events,
                                                std::string* error);
  bool SendHello() override;
  Received ReceiveSample(double timeout_s, controller::CapsuleMessage* sample) override;
  const LinkStats& stats() const override { return port_.stats(); }

 private:
  PacketPort port_;
};

}  // namespace capsim::hardware
