// The per-header lists of message layouts (layouts_<header>.cpp), gathered by layout_registry.cpp. A new
// header in ipc/messages/ gets a layouts_<header>.cpp and a line here and in AllMessageLayouts().
#pragma once

#include <vector>

#include "record/message_layout.hpp"

namespace locomanip::record {
std::vector<const MessageLayout*> SystemMessageLayouts();
std::vector<const MessageLayout*> RobotMessageLayouts();
std::vector<const MessageLayout*> EstimateMessageLayouts();
std::vector<const MessageLayout*> PlanMessageLayouts();
}  // namespace locomanip::record
