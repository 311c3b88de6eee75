#pragma once
// An in-process bus::Participant for unit tests of nodes: no DDS, no threads, no clocks.
// A write is recorded (written<T>()) and handed at once, on the writer's thread, to every
// reader of the same topic made from this participant (callback, or its queue). deliver()
// and deliver_event() play the remote side: a sample or event as a DDS reader would get it.
// QoS is not modelled (every reader gets every sample, in order, nothing lost).

#include <chrono>
#include <cstddef>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "twistmocap/bus/participant.hpp"

namespace twistmocap::test {

class FakeParticipant final : public bus::Participant {
 public:
  bus::Vendor vendor() const override { return bus::Vendor::FastDds; }
  int domain_id() const override { return 0; }
  const std::string& name() const override { return name_; }

  /// Everything written on T's topic (name: empty = the standard one), in order.
  template <class T>
  const std::vector<T>& written(const std::string& topic = {}) {
    return channel<T>(topic).written;
  }
  /// A sample from a remote writer: to every local reader of the topic.
  template <class T>
  void deliver(const T& sample, const std::string& topic = {}) {
    for (FakeReader<T>* r : channel<T>(topic).readers) r->receive(sample);
  }
  template <class T>
  void deliver_event(const bus::ReaderEvent& event, const std::string& topic = {}) {
    for (FakeReader<T>* r : channel<T>(topic).readers) r->receive_event(event);
  }
  template <class T>
  std::size_t readers(const std::string& topic = {}) {
    return channel<T>(topic).readers.size();
  }

 private:
  template <class T>
  class FakeReader;

  template <class T>
  struct Channel {
    std::vector<T> written;
    std::vector<FakeReader<T>*> readers;
    std::size_t writers = 0;
  };

  template <class T>
  static std::string resolve(const std::string& topic) {
    return topic.empty() ? std::string(bus::topic_name(bus::TopicTraits<T>::topic)) : topic;
  }

  template <class T>
  Channel<T>& channel(const std::string& topic) {
    return std::get<std::map<std::string, Channel<T>>>(channels_)[resolve<T>(topic)];
  }

  template <class T>
  class FakeWriter final : public bus::Writer<T> {
   public:
    FakeWriter(FakeParticipant& p, std::string topic) : p_(p), topic_(std::move(topic)) { ++p_.channel<T>(topic_).writers; }
    ~FakeWriter() override { --p_.channel<T>(topic_).writers; }
    bool write(const T& sample) override {
      Channel<T>& c = p_.channel<T>(topic_);
      c.written.push_back(sample);
      for (FakeReader<T>* r : c.readers) r->receive(sample);
      return true;
    }
    bool dispose(const bus::InstanceKey& key) override { return instance_event(bus::ReaderEventKind::InstanceDisposed, key); }
    bool unregister(const bus::InstanceKey& key) override {
      return instance_event(bus::ReaderEventKind::InstanceNoWriters, key);
    }
    std::size_t matched_count() const override { return p_.channel<T>(topic_).readers.size(); }
    bool wait_for_matched(std::size_t count, std::chrono::milliseconds) override { return matched_count() >= count; }
    bool wait_for_acknowledgments(std::chrono::milliseconds) override { return true; }  // delivered at write
    const std::string& topic_name() const override { return topic_; }

   private:
    bool instance_event(bus::ReaderEventKind kind, const bus::InstanceKey& key) {
      bus::ReaderEvent e;
      e.kind = kind;
      e.key = key;
      for (FakeReader<T>* r : p_.channel<T>(topic_).readers) r->receive_event(e);
      return true;
    }
    FakeParticipant& p_;
    std::string topic_;
  };

  template <class T>
  class FakeReader final : public bus::Reader<T> {
   public:
    FakeReader(FakeParticipant& p, std::string topic, bus::ReaderOptions<T> o)
        : p_(p), topic_(std::move(topic)), options_(std::move(o)) {
      p_.channel<T>(topic_).readers.push_back(this);
    }
    ~FakeReader() override { std::erase(p_.channel<T>(topic_).readers, this); }
    void receive(const T& s) {
      if (options_.on_sample) return options_.on_sample(s);
      if (queue_.size() >= options_.queue_capacity) {
        queue_.pop_front();
        ++dropped_;
      }
      queue_.push_back(s);
    }
    void receive_event(const bus::ReaderEvent& e) {
      if (options_.on_event) return options_.on_event(e);
      events_.push_back(e);
    }
    std::size_t take(std::vector<T>& out) override { return move_out(queue_, out); }
    std::size_t take_events(std::vector<bus::ReaderEvent>& out) override { return move_out(events_, out); }
    bool wait(std::chrono::milliseconds) override { return !queue_.empty() || !events_.empty(); }
    std::uint64_t dropped() const override { return dropped_; }
    std::size_t matched_count() const override { return p_.channel<T>(topic_).writers; }
    bool wait_for_matched(std::size_t count, std::chrono::milliseconds) override { return matched_count() >= count; }
    const std::string& topic_name() const override { return topic_; }

   private:
    template <class U>
    static std::size_t move_out(std::deque<U>& from, std::vector<U>& to) {
      const std::size_t n = from.size();
      to.insert(to.end(), from.begin(), from.end());
      from.clear();
      return n;
    }
    FakeParticipant& p_;
    std::string topic_;
    bus::ReaderOptions<T> options_;
    std::deque<T> queue_;
    std::deque<bus::ReaderEvent> events_;
    std::uint64_t dropped_ = 0;
  };

  template <class T>
  std::unique_ptr<bus::Writer<T>> writer(const bus::WriterOptions& o) {
    return std::make_unique<FakeWriter<T>>(*this, resolve<T>(o.topic_name));
  }
  template <class T>
  std::unique_ptr<bus::Reader<T>> reader(const bus::ReaderOptions<T>& o) {
    return std::make_unique<FakeReader<T>>(*this, resolve<T>(o.topic_name), o);
  }

 protected:
  std::unique_ptr<bus::Writer<bus::ImuSample>> create_writer(const bus::WriterOptions& o, bus::TypeTag<bus::ImuSample>) override { return writer<bus::ImuSample>(o); }
  std::unique_ptr<bus::Writer<bus::ImuHubSample>> create_writer(const bus::WriterOptions& o, bus::TypeTag<bus::ImuHubSample>) override { return writer<bus::ImuHubSample>(o); }
  std::unique_ptr<bus::Writer<bus::Skeleton>> create_writer(const bus::WriterOptions& o, bus::TypeTag<bus::Skeleton>) override { return writer<bus::Skeleton>(o); }
  std::unique_ptr<bus::Writer<bus::Calibration>> create_writer(const bus::WriterOptions& o, bus::TypeTag<bus::Calibration>) override { return writer<bus::Calibration>(o); }
  std::unique_ptr<bus::Writer<bus::Command>> create_writer(const bus::WriterOptions& o, bus::TypeTag<bus::Command>) override { return writer<bus::Command>(o); }
  std::unique_ptr<bus::Writer<bus::Status>> create_writer(const bus::WriterOptions& o, bus::TypeTag<bus::Status>) override { return writer<bus::Status>(o); }
  std::unique_ptr<bus::Reader<bus::ImuSample>> create_reader(const bus::ReaderOptions<bus::ImuSample>& o, bus::TypeTag<bus::ImuSample>) override { return reader(o); }
  std::unique_ptr<bus::Reader<bus::ImuHubSample>> create_reader(const bus::ReaderOptions<bus::ImuHubSample>& o, bus::TypeTag<bus::ImuHubSample>) override { return reader(o); }
  std::unique_ptr<bus::Reader<bus::Skeleton>> create_reader(const bus::ReaderOptions<bus::Skeleton>& o, bus::TypeTag<bus::Skeleton>) override { return reader(o); }
  std::unique_ptr<bus::Reader<bus::Calibration>> create_reader(const bus::ReaderOptions<bus::Calibration>& o, bus::TypeTag<bus::Calibration>) override { return reader(o); }
  std::unique_ptr<bus::Reader<bus::Command>> create_reader(const bus::ReaderOptions<bus::Command>& o, bus::TypeTag<bus::Command>) override { return reader(o); }
  std::unique_ptr<bus::Reader<bus::Status>> create_reader(const bus::ReaderOptions<bus::Status>& o, bus::TypeTag<bus::Status>) override { return reader(o); }
#define TWISTMOCAP_FAKE_ROS2(T)                                                                                    \
  std::unique_ptr<bus::Writer<bus::ros2::T>> create_writer(const bus::WriterOptions& o, bus::TypeTag<bus::ros2::T>) \
      override {                                                                                                   \
    return writer<bus::ros2::T>(o);                                                                                \
  }                                                                                                                \
  std::unique_ptr<bus::Reader<bus::ros2::T>> create_reader(const bus::ReaderOptions<bus::ros2::T>& o,             \
                                                           bus::TypeTag<bus::ros2::T>) override {                 \
    return reader(o);                                                                                              \
  }
  TWISTMOCAP_FAKE_ROS2(TFMessage)
  TWISTMOCAP_FAKE_ROS2(JointState)
  TWISTMOCAP_FAKE_ROS2(String)
  TWISTMOCAP_FAKE_ROS2(Imu)
#undef TWISTMOCAP_FAKE_ROS2

 private:
  std::string name_ = "fake";
  std::tuple<std::map<std::string, Channel<bus::ImuSample>>, std::map<std::string, Channel<bus::Skeleton>>,
             std::map<std::string, Channel<bus::Calibration>>, std::map<std::string, Channel<bus::Command>>,
             std::map<std::string, Channel<bus::Status>>, std::map<std::string, Channel<bus::ros2::TFMessage>>,
             std::map<std::string, Channel<bus::ros2::JointState>>, std::map<std::string, Channel<bus::ros2::String>>,
             std::map<std::string, Channel<bus::ros2::Imu>>,
             std::map<std::string, Channel<bus::ImuHubSample>>>
      channels_;
};

}  // namespace twistmocap::test
