#include "tools/replay/recording.hpp"

#include <algorithm>
#include <cstring>
#include <memory>

#include "ipc/message.hpp"
#include "ipc/messages/system.hpp"
#include "record/json.hpp"
#include "record/mcap_reader.hpp"
#include "record/message_codec.hpp"

namespace locomanip::replay {

bool Recording::lockstep() const {
  auto it = deployment.find("clock");
  if (it != deployment.end()) return it->second == "lockstep";
  // No deployment record (a recording made outside the supervisor): simulated time starts at 0, CLOCK_MONOTONIC
  // is far beyond an hour after boot on any machine that recorded something worth replaying.
  int64_t first = INT64_MAX;
  for (const auto& [name, c] : channels)
    if (!c.messages.empty()) first = std::min(first, c.messages.front().stamp_ns);
  return first != INT64_MAX && first < 3600'000'000'000LL;
}

std::map<std::string, std::string> Recording::variables() const {
  std::map<std::string, std::string> v;
  for (const auto& [k, value] : deployment)
    if (k.rfind("var.", 0) == 0) v[k.substr(4)] = value;
  return v;
}

Recording LoadRecording(const std::string& path, const LoadOptions& options) {
  Recording r;
  r.path = path;
  std::unique_ptr<record::McapReader> reader;
  try {
    reader = std::make_unique<record::McapReader>(path);
  } catch (const record::McapError& e) {
    throw ReplayError(std::string("cannot replay: ") + e.what());
  }
  std::map<uint16_t, RecordedChannel*> by_id;
  std::map<uint16_t, bool> skipped;
  std::string bytes, error;
  std::vector<std::string> decode_errors;
  reader->ReadAll([&](const record::MessageView& m) {
    auto it = by_id.find(m.channel_id);
    if (it == by_id.end()) {
      if (skipped.count(m.channel_id)) return;
      auto ch = reader->channels().find(m.channel_id);
      if (ch == reader->channels().end()) {
        skipped[m.channel_id] = true;
        decode_errors.push_back("message on unknown channel id " + std::to_string(m.channel_id));
        return;
      }
      const record::Channel& c = ch->second;
      auto md = [&](const char* k) {
        auto f = c.metadata.find(k);
        return f == c.metadata.end() ? std::string() : f->second;
      };
      const std::string kind = md("kind");
      if (kind != "latest" && !(options.rings && kind == "ring")) {
        skipped[m.channel_id] = true;
        return;
      }
      const std::string type = md("type_name");
      const record::MessageLayout* layout = record::FindMessageLayout(type);
      if (layout == nullptr) {
        r.warnings.push_back("channel " + c.topic + ": type '" + type + "' is unknown to this build: not replayed");
        skipped[m.channel_id] = true;
        return;
      }
      if (md("layout_hash") != record::LayoutHashText(layout->layout_hash)) {
        throw ReplayError("cannot replay " + path + ": channel " + c.topic + " has type " + type + " with layout hash " +
                          md("layout_hash") + ", this build's is " + record::LayoutHashText(layout->layout_hash) +
                          " (the message layout changed since the recording)");
      }
      RecordedChannel& rc = r.channels[c.topic];
      rc.name = c.topic;
      rc.kind = kind;
      rc.layout = layout;
      it = by_id.emplace(m.channel_id, &rc).first;
    }
    record::Json json;
    if (!record::ParseJson(m.data, &json, &error) ||
        !record::DecodeJson(*it->second->layout, json, &bytes, &error)) {
      if (decode_errors.size() < 10)
        decode_errors.push_back("channel " + it->second->name + " message seq " + std::to_string(m.sequence) + ": " +
                                error);
      return;
    }
    ipc::MsgHeader h;
    std::memcpy(&h, bytes.data(), sizeof(h));
    RecordedMessage rm;
    rm.stamp_ns = h.stamp_ns;
    rm.seq = h.seq;
    rm.writer_id = h.writer_id;
    rm.bytes = bytes;
    it->second->messages.push_back(std::move(rm));
  });
  for (const auto& md : reader->metadata()) {
    if (md.name == "locomanip.config_file" && r.config_path.empty()) {
      auto p = md.metadata.find("path");
      auto c = md.metadata.find("content");
      if (p != md.metadata.end() && c != md.metadata.end()) {
        r.config_path = p->second;
        r.config_content = c->second;
      }
    } else if (md.name == "locomanip.deployment") {
      r.deployment = md.metadata;
    }
  }
  std::vector<std::string> damage = reader->errors();
  for (const auto& e : decode_errors) damage.push_back(e);
  if (!damage.empty()) {
    std::string text;
    for (const auto& e : damage) text += "\n  " + e;
    if (!options.allow_damaged)
      throw ReplayError("cannot replay " + path + ": the file is damaged (" + std::to_string(damage.size()) +
                        " problem(s); --allow-damaged replays the readable part):" + text);
    r.warnings.push_back("damaged file, replaying the readable part:" + text);
  }
  if (r.channels.empty()) throw ReplayError("cannot replay " + path + ": it has no latest-value channel this build knows");

  // Writers: a message's header.writer_id is its writer's pid (ipc::LatestWriter), and every process's health
  // record carries its pid and name.
  std::map<uint32_t, std::string> pid_name;
  for (const auto& [name, c] : r.channels) {
    if (name.rfind("health.", 0) != 0 || c.layout == nullptr ||
        std::strcmp(c.layout->type_name, ipc::ProcessHealth::kTypeName) != 0)
      continue;
    for (const auto& m : c.messages) {
      ipc::ProcessHealth h;
      std::memcpy(&h, m.bytes.data(), sizeof(h));
      pid_name[static_cast<uint32_t>(h.pid)] = std::string(h.name, strnlen(h.name, sizeof(h.name)));
    }
  }
  for (auto& [name, c] : r.channels) {
    for (const auto& m : c.messages) {
      auto it = pid_name.find(m.writer_id);
      if (it != pid_name.end()) {
        c.writer = it->second;
        break;
      }
    }
  }
  return r;
}

}  // namespace locomanip::replay
