// UDP implementations of the controller's links (see links.h).
#include <utility>

#include "hardware/links.h"
#include "hardware/message_convert.h"
#include "hardware/udp_channel.h"

namespace capsim::hardware {

UdpRobotLink::UdpRobotLink(std::unique_ptr<DatagramChannel> channel, EventLog* events)
    : port_(std::move(channel), "robot", events) {}

std::unique_ptr<UdpRobotLink> UdpRobotLink::Connect(const std::string& host, int port,
                                                    EventLog* events, std::string* error) {
  std::unique_ptr<UdpChannel> channel = UdpChannel::Connect(host, port, error);
  if (!channel) return nullptr;
  return std::make_unique<UdpRobotLink>(std::move(channel), events);
}

bool UdpRobotLink::SendHello(int dof) {
  Packet p;
  p.header.type = MessageType::kHello;
  p.hello.dof = static_cast<std::uint32_t>(dof);
  p.hello.role = 1;
  return port_.Send(&p);
}

bool UdpRobotLink::SendTargets(const JointTargets& targets, double time) {
  Packet p;
  p.header.type = MessageType::kJointTargets;
  p.header.time = time;
  p.targets = targets;
  return port_.Send(&p);
}

Received UdpRobotLink::ReceiveState(double timeout_s, Header* header, JointState* state) {
  const double deadline = MonotonicSeconds() + timeout_s;
  Packet p;
  while (port_.Receive(&p, deadline - MonotonicSeconds())) {
    if (p.header.type == MessageType::kBye) return Received::kBye;
    if (p.header.type != MessageType::kJointState) continue;  // not for this end: ignored
    *header = p.header;
    *state = p.joint_state;
    return Received::kData;
  }
  return Received::kNothing;
}

UdpSensorLink::UdpSensorLink(std::unique_ptr<DatagramChannel> channel, EventLog* events)
    : port_(std::move(channel), "sensor", events) {}

std::unique_ptr<UdpSensorLink> UdpSensorLink::Connect(const std::string& host, int port,
                                                      EventLog* events, std::string* error) {
  std::unique_ptr<UdpChannel> channel = UdpChannel::Connect(host, port, error);
  if (!channel) return nullptr;
  return std::make_unique<UdpSensorLink>(std::move(channel), events);
}

bool UdpSensorLink::SendHello() {
  Packet p;
  p.header.type = MessageType::kHello;
  p.hello.role = 2;
  return port_.Send(&p);
}

Received UdpSensorLink::ReceiveSample(double timeout_s, controller::CapsuleMessage* sample) {
  const double deadline = MonotonicSeconds() + timeout_s;
  Packet p;
  while (port_.Receive(&p, deadline - MonotonicSeconds())) {
    if (p.header.type == MessageType::kBye) return Received::kBye;
    if (PacketToCapsuleMessage(p, sample)) return Received::kData;
  }
  return Received::kNothing;
}

}  // namespace capsim::hardware
