#include <string>

#include "record/layout_lists.hpp"
#include "record/message_layout.hpp"

namespace locomanip::record {

const char* ToString(FieldKind k) noexcept {
  switch (k) {
    case FieldKind::kU8:
      return "uint8";
    case FieldKind::kU16:
      return "uint16";
    case FieldKind::kU32:
      return "uint32";
    case FieldKind::kU64:
      return "uint64";
    case FieldKind::kI8:
      return "int8";
    case FieldKind::kI16:
      return "int16";
    case FieldKind::kI32:
      return "int32";
    case FieldKind::kI64:
      return "int64";
    case FieldKind::kF32:
      return "float32";
    case FieldKind::kF64:
      return "float64";
    case FieldKind::kChar:
      return "char";
    case FieldKind::kStruct:
      return "struct";
  }
  return "?";
}

const std::vector<const MessageLayout*>& AllMessageLayouts() {
  static const std::vector<const MessageLayout*> all = [] {
    std::vector<const MessageLayout*> v;
    for (auto* list : {SystemMessageLayouts, RobotMessageLayouts, EstimateMessageLayouts, PlanMessageLayouts})
      for (const MessageLayout* m : list()) v.push_back(m);
    return v;
  }();
  return all;
}

const MessageLayout* FindMessageLayout(std::string_view type_name) {
  for (const MessageLayout* m : AllMessageLayouts())
    if (type_name == m->type_name) return m;
  return nullptr;
}

}  // namespace locomanip::record
