// Field tables of the shared-memory messages: for each message type (ipc/messages/*.hpp) a table of its
// fields — name, byte offset, element type, array dimensions, nested struct — written once in
// record/layouts_*.cpp, one file per message header. The tables drive the JSON encoding of recorded
// messages, their JSON Schema, CSV export and the way back from JSON to the exact shared-memory bytes
// (message_codec.hpp).
//
// A table cannot drift from its struct: offsets come from offsetof, element types and array extents from
// decltype of the member, and LOCOMANIP_RECORD_LAYOUT static_asserts that the fields, in order, tile the
// struct exactly (each starts where the previous one ends and the last one ends at sizeof). Adding, removing,
// reordering or retyping a member without updating its table breaks the build.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>
#include <vector>

#include "ipc/message.hpp"

namespace locomanip::record {

enum class FieldKind : uint8_t { kU8, kU16, kU32, kU64, kI8, kI16, kI32, kI64, kF32, kF64, kChar, kStruct };
const char* ToString(FieldKind k) noexcept;  // "uint8", ..., "float64", "char", "struct"

struct StructLayout;

struct FieldDesc {
  const char* name;
  uint32_t offset;
  FieldKind kind;
  uint32_t elem_size;  // bytes of one element (sizeof the nested struct for kStruct)
  uint32_t rank;       // 0 scalar, up to 3 array dimensions
  uint32_t dims[3];
  const StructLayout* sub;  // kStruct only

  constexpr uint32_t elements() const noexcept {
    uint32_t n = 1;
    for (uint32_t i = 0; i < rank; ++i) n *= dims[i];
    return n;
  }
  constexpr uint32_t size() const noexcept { return elem_size * elements(); }
};

struct StructLayout {
  const char* name;
  uint32_t size;
  const FieldDesc* fields;
  uint32_t num_fields;
};

// A recordable message type: its identity as the segment header states it, and its field table.
struct MessageLayout {
  const char* type_name;  // T::kTypeName
  uint32_t version;       // T::kVersion
  uint64_t layout_hash;   // ipc::LayoutHash<T>()
  uint32_t size;          // sizeof(T)
  const StructLayout* layout;
};

// Specialised once per struct by LOCOMANIP_RECORD_LAYOUT.
template <class S>
struct LayoutOf;

namespace detail {
template <class E>
constexpr FieldKind KindOf() {
  if constexpr (std::is_enum_v<E>) {
    return KindOf<std::underlying_type_t<E>>();
  } else if constexpr (std::is_same_v<E, char>) {
    return FieldKind::kChar;
  } else if constexpr (std::is_same_v<E, float>) {
    static_assert(sizeof(float) == 4);
    return FieldKind::kF32;
  } else if constexpr (std::is_same_v<E, double>) {
    static_assert(sizeof(double) == 8);
    return FieldKind::kF64;
  } else if constexpr (std::is_integral_v<E> && !std::is_same_v<E, bool>) {
    if constexpr (std::is_unsigned_v<E>) {
      return sizeof(E) == 1   ? FieldKind::kU8
             : sizeof(E) == 2 ? FieldKind::kU16
             : sizeof(E) == 4 ? FieldKind::kU32
                              : FieldKind::kU64;
    } else {
      return sizeof(E) == 1   ? FieldKind::kI8
             : sizeof(E) == 2 ? FieldKind::kI16
             : sizeof(E) == 4 ? FieldKind::kI32
                              : FieldKind::kI64;
    }
  } else {
    static_assert(std::is_class_v<E> && std::is_trivially_copyable_v<E>, "unsupported field type");
    return FieldKind::kStruct;
  }
}
template <class E>
constexpr const StructLayout* SubLayout() {
  if constexpr (std::is_class_v<E>) {
    return &LayoutOf<E>::value;
  } else {
    return nullptr;
  }
}
}  // namespace detail

template <class M>
constexpr FieldDesc MakeField(const char* name, std::size_t offset) {
  static_assert(std::rank_v<M> <= 3, "arrays of more than 3 dimensions are not supported");
  using E = std::remove_cv_t<std::remove_all_extents_t<M>>;
  return FieldDesc{name,
                   static_cast<uint32_t>(offset),
                   detail::KindOf<E>(),
                   static_cast<uint32_t>(sizeof(E)),
                   static_cast<uint32_t>(std::rank_v<M>),
                   {static_cast<uint32_t>(std::extent_v<M, 0>), static_cast<uint32_t>(std::extent_v<M, 1>),
                    static_cast<uint32_t>(std::extent_v<M, 2>)},
                   detail::SubLayout<E>()};
}

// True when the fields, in order, tile [0, sizeof(S)) without gap or overlap.
template <class S>
constexpr bool TilesExactly() {
  uint32_t cursor = 0;
  for (const FieldDesc& f : LayoutOf<S>::fields) {
    if (f.offset != cursor) return false;
    cursor += f.size();
  }
  return cursor == sizeof(S);
}

template <ipc::ShmMessage T>
constexpr MessageLayout MakeMessageLayout() {
  return MessageLayout{T::kTypeName, T::kVersion, ipc::LayoutHash<T>(), static_cast<uint32_t>(sizeof(T)),
                       &LayoutOf<T>::value};
}

// Every message type with a field table (one entry per type; order of ipc/messages/). Defined in
// layout_registry.cpp from the lists of the layouts_*.cpp files.
const std::vector<const MessageLayout*>& AllMessageLayouts();
// By type name; nullptr when there is no table for it.
const MessageLayout* FindMessageLayout(std::string_view type_name);

}  // namespace locomanip::record

// LOCOMANIP_RECORD_LAYOUT(Type, F(member), F(member), ...): the field table of Type, in declaration order.
// Use inside namespace locomanip::record. F(m) takes the member's name; everything else is derived from the
// struct.
#define LOCOMANIP_RECORD_FIELD(m) ::locomanip::record::MakeField<decltype(Self::m)>(#m, offsetof(Self, m))
#define LOCOMANIP_RECORD_LAYOUT(TYPE, ...)                                                                \
  template <>                                                                                             \
  struct LayoutOf<TYPE> {                                                                                 \
    using Self = TYPE;                                                                                    \
    static constexpr FieldDesc fields[] = {__VA_ARGS__};                                                  \
    static constexpr StructLayout value{#TYPE, sizeof(TYPE), fields,                                      \
                                        static_cast<uint32_t>(sizeof(fields) / sizeof(fields[0]))};       \
  };                                                                                                      \
  static_assert(TilesExactly<TYPE>(),                                                                     \
                "the field table of " #TYPE                                                               \
                " does not match the struct (a member was added, removed, reordered or resized): update " \
                "record/layouts_*.cpp")

namespace locomanip::record {
#define F LOCOMANIP_RECORD_FIELD
LOCOMANIP_RECORD_LAYOUT(ipc::MsgHeader, F(version), F(writer_id), F(seq), F(stamp_ns), F(reserved0),
                        F(reserved1));
#undef F
}  // namespace locomanip::record
