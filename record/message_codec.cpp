#include "record/message_codec.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace locomanip::record {
namespace {

template <class T>
T Load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <class T>
void AppendNumber(std::string* out, T v) {
  char buf[64];
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(v)) {
      *out += "null";
      return;
    }
    if (v == 0 && std::signbit(v)) {  // "-0" would read back as the integer 0: the sign bit is kept
      *out += "-0.0";
      return;
    }
  }
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, r.ptr);
}

// `s` as a JSON string literal (quotes included). Bytes >= 0x80 and control characters are written as \u00XX,
// so any byte string survives a round trip (DecodeJson maps U+0000..U+00FF back to single bytes).
void AppendJsonString(std::string* out, std::string_view s) {
  out->push_back('"');
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        *out += "\\\"";
        break;
      case '\\':
        *out += "\\\\";
        break;
      case '\n':
        *out += "\\n";
        break;
      case '\t':
        *out += "\\t";
        break;
      case '\r':
        *out += "\\r";
        break;
      default:
        if (c < 0x20 || c >= 0x80) {
          char b[8];
          std::snprintf(b, sizeof(b), "\\u%04x", c);
          *out += b;
        } else {
          out->push_back(static_cast<char>(c));
        }
    }
  }
  out->push_back('"');
}

void EncodeElement(const FieldDesc& f, const unsigned char* p, std::string* out);

void EncodeStruct(const StructLayout& s, const unsigned char* base, std::string* out) {
  out->push_back('{');
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    if (i > 0) out->push_back(',');
    AppendJsonString(out, f.name);
    out->push_back(':');
    const unsigned char* p = base + f.offset;
    if (f.kind == FieldKind::kChar) {
      // The last dimension is the text; outer dimensions are arrays of texts.
      const uint32_t len = f.rank > 0 ? f.dims[f.rank - 1] : 1;
      const uint32_t texts = f.elements() / len;
      if (f.rank > 1) out->push_back('[');
      for (uint32_t t = 0; t < texts; ++t) {
        if (t > 0) out->push_back(',');
        const char* txt = reinterpret_cast<const char*>(p + t * len);
        AppendJsonString(out, std::string_view(txt, strnlen(txt, len)));
      }
      if (f.rank > 1) out->push_back(']');
      continue;
    }
    if (f.rank == 0) {
      EncodeElement(f, p, out);
      continue;
    }
    // Nested arrays, row-major.
    struct Emit {
      const FieldDesc& f;
      std::string* out;
      void Dim(uint32_t d, const unsigned char* q) const {
        out->push_back('[');
        uint32_t stride = f.elem_size;
        for (uint32_t k = d + 1; k < f.rank; ++k) stride *= f.dims[k];
        for (uint32_t i = 0; i < f.dims[d]; ++i) {
          if (i > 0) out->push_back(',');
          if (d + 1 == f.rank) {
            EncodeElement(f, q + i * f.elem_size, out);
          } else {
            Dim(d + 1, q + i * stride);
          }
        }
        out->push_back(']');
      }
    };
    Emit{f, out}.Dim(0, p);
  }
  out->push_back('}');
}

void EncodeElement(const FieldDesc& f, const unsigned char* p, std::string* out) {
  switch (f.kind) {
    case FieldKind::kU8:
      AppendNumber(out, Load<uint8_t>(p));
      break;
    case FieldKind::kU16:
      AppendNumber(out, Load<uint16_t>(p));
      break;
    case FieldKind::kU32:
      AppendNumber(out, Load<uint32_t>(p));
      break;
    case FieldKind::kU64:
      AppendNumber(out, Load<uint64_t>(p));
      break;
    case FieldKind::kI8:
      AppendNumber(out, static_cast<int>(Load<int8_t>(p)));
      break;
    case FieldKind::kI16:
      AppendNumber(out, Load<int16_t>(p));
      break;
    case FieldKind::kI32:
      AppendNumber(out, Load<int32_t>(p));
      break;
    case FieldKind::kI64:
      AppendNumber(out, Load<int64_t>(p));
      break;
    case FieldKind::kF32:
      AppendNumber(out, Load<float>(p));
      break;
    case FieldKind::kF64:
      AppendNumber(out, Load<double>(p));
      break;
    case FieldKind::kChar:
      AppendNumber(out, static_cast<int>(Load<char>(p)));
      break;
    case FieldKind::kStruct:
      EncodeStruct(*f.sub, p, out);
      break;
  }
}

Json SchemaOfStruct(const StructLayout& s);

Json SchemaOfElement(const FieldDesc& f) {
  switch (f.kind) {
    case FieldKind::kF32:
    case FieldKind::kF64:
      return {{"type", {"number", "null"}}};
    case FieldKind::kChar:
      return {{"type", "string"}, {"maxLength", f.rank > 0 ? f.dims[f.rank - 1] : 1}};
    case FieldKind::kStruct:
      return SchemaOfStruct(*f.sub);
    default: {
      const bool is_signed = f.kind == FieldKind::kI8 || f.kind == FieldKind::kI16 ||
                             f.kind == FieldKind::kI32 || f.kind == FieldKind::kI64;
      const unsigned bits = f.elem_size * 8;
      Json schema = {{"type", "integer"}};
      if (is_signed) {
        schema["minimum"] = -static_cast<int64_t>((1ull << (bits - 1)) - 1) - 1;
        schema["maximum"] = static_cast<int64_t>((1ull << (bits - 1)) - 1);
      } else {
        schema["minimum"] = 0;
        schema["maximum"] = bits == 64 ? std::numeric_limits<uint64_t>::max() : (1ull << bits) - 1;
      }
      return schema;
    }
  }
}

// The type, properties and required members of a struct's schema.
void StructMembers(const StructLayout& s, Json* schema) {
  Json properties = Json::object(), required = Json::array();
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    const uint32_t array_dims = f.kind == FieldKind::kChar && f.rank > 0 ? f.rank - 1 : f.rank;
    Json wrapped = SchemaOfElement(f);
    for (int d = static_cast<int>(array_dims) - 1; d >= 0; --d)
      wrapped = {
          {"type", "array"}, {"minItems", f.dims[d]}, {"maxItems", f.dims[d]}, {"items", std::move(wrapped)}};
    // Annotate the outermost schema of the field with its C type and offset.
    std::string ctype = f.kind == FieldKind::kStruct ? f.sub->name : ToString(f.kind);
    for (uint32_t d = 0; d < f.rank; ++d) ctype += "[" + std::to_string(f.dims[d]) + "]";
    wrapped["x-ctype"] = ctype;
    wrapped["x-offset"] = f.offset;
    properties[f.name] = std::move(wrapped);
    required.push_back(f.name);
  }
  (*schema)["type"] = "object";
  (*schema)["properties"] = std::move(properties);
  (*schema)["required"] = std::move(required);
}

Json SchemaOfStruct(const StructLayout& s) {
  Json schema = {{"title", s.name}};
  StructMembers(s, &schema);
  return schema;
}

// ---- decoding ----

// A JSON integer within T's range (1.0 and 1e3 are not integers).
template <class T>
bool ParseInteger(const Json& v, T* out) {
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    if (u > static_cast<uint64_t>(std::numeric_limits<T>::max())) return false;
    *out = static_cast<T>(u);
    return true;
  }
  if (!v.is_number_integer()) return false;
  const int64_t i = v.get<int64_t>();
  if constexpr (std::is_unsigned_v<T>) {
    if (i < 0 || static_cast<uint64_t>(i) > static_cast<uint64_t>(std::numeric_limits<T>::max()))
      return false;
  } else {
    if (i < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
        i > static_cast<int64_t>(std::numeric_limits<T>::max()))
      return false;
  }
  *out = static_cast<T>(i);
  return true;
}

// A float field: a JSON number (an integer one converted once, not through double), null → quiet NaN.
template <class T>
bool ParseFloat(const Json& v, T* out) {
  if (v.is_null()) {
    *out = std::numeric_limits<T>::quiet_NaN();
  } else if (v.is_number_unsigned()) {
    *out = static_cast<T>(v.get<uint64_t>());
  } else if (v.is_number_integer()) {
    *out = static_cast<T>(v.get<int64_t>());
  } else if (v.is_number_float()) {
    *out = static_cast<T>(v.get<double>());
  } else {
    return false;
  }
  return true;
}

// The bytes of a text field from a JSON string (UTF-8): U+0000..U+00FF become the single byte of that value
// (EncodeJson writes every byte >= 0x80 as \u00XX), other characters stay UTF-8.
std::string TextBytes(const std::string& utf8) {
  std::string out;
  out.reserve(utf8.size());
  for (std::size_t i = 0; i < utf8.size(); ++i) {
    const auto c = static_cast<unsigned char>(utf8[i]);
    if ((c == 0xC2 || c == 0xC3) && i + 1 < utf8.size()) {
      out.push_back(static_cast<char>(((c & 0x1F) << 6) | (static_cast<unsigned char>(utf8[i + 1]) & 0x3F)));
      ++i;
    } else {
      out.push_back(static_cast<char>(c));
    }
  }
  return out;
}

template <class T>
void Store(unsigned char* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

bool DecodeElement(const FieldDesc& f, const Json& v, unsigned char* p, const std::string& path,
                   std::string* error);

bool DecodeText(const FieldDesc& f, const Json& m, unsigned char* p, const std::string& fpath,
                std::string* error) {
  const uint32_t len = f.rank > 0 ? f.dims[f.rank - 1] : 1;
  const uint32_t texts = f.elements() / len;
  std::vector<const Json*> items;
  if (f.rank > 1) {
    if (!m.is_array() || m.size() != texts) {
      *error = fpath + ": expected an array of " + std::to_string(texts) + " strings";
      return false;
    }
    for (const auto& it : m) items.push_back(&it);
  } else {
    items.push_back(&m);
  }
  for (uint32_t t = 0; t < texts; ++t) {
    const std::string bytes = items[t]->is_string() ? TextBytes(items[t]->get_ref<const std::string&>()) : "";
    if (!items[t]->is_string() || bytes.size() > len) {
      *error = fpath + ": expected a string of at most " + std::to_string(len) + " bytes";
      return false;
    }
    std::memset(p + t * len, 0, len);
    std::memcpy(p + t * len, bytes.data(), bytes.size());
  }
  return true;
}

// Nested arrays, row-major.
struct ArrayWalk {
  const FieldDesc& f;
  std::string* error;
  bool Dim(uint32_t d, const Json& a, unsigned char* q, const std::string& at) const {
    if (!a.is_array() || a.size() != f.dims[d]) {
      *error = at + ": expected an array of " + std::to_string(f.dims[d]) + " elements";
      return false;
    }
    uint32_t stride = f.elem_size;
    for (uint32_t k = d + 1; k < f.rank; ++k) stride *= f.dims[k];
    for (uint32_t i = 0; i < f.dims[d]; ++i) {
      const std::string ip = at + "[" + std::to_string(i) + "]";
      const bool ok = d + 1 == f.rank ? DecodeElement(f, a[i], q + i * f.elem_size, ip, error)
                                      : Dim(d + 1, a[i], q + i * stride, ip);
      if (!ok) return false;
    }
    return true;
  }
};

bool DecodeStruct(const StructLayout& s, const Json& v, unsigned char* base, const std::string& path,
                  std::string* error) {
  if (!v.is_object()) {
    *error = (path.empty() ? std::string("message") : path) + ": expected an object";
    return false;
  }
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    const std::string fpath = path.empty() ? f.name : path + "." + f.name;
    const auto m = v.find(f.name);
    if (m == v.end()) {
      *error = fpath + ": missing";
      return false;
    }
    unsigned char* p = base + f.offset;
    const bool ok = f.kind == FieldKind::kChar ? DecodeText(f, *m, p, fpath, error)
                    : f.rank == 0              ? DecodeElement(f, *m, p, fpath, error)
                                               : ArrayWalk{f, error}.Dim(0, *m, p, fpath);
    if (!ok) return false;
  }
  return true;
}

template <class T>
bool DecodeInteger(const Json& v, unsigned char* p) {
  T x;
  if (!ParseInteger(v, &x)) return false;
  Store(p, x);
  return true;
}

template <class T>
bool DecodeFloat(const Json& v, unsigned char* p) {
  T x;
  if (!ParseFloat(v, &x)) return false;
  Store(p, x);
  return true;
}

bool DecodeElement(const FieldDesc& f, const Json& v, unsigned char* p, const std::string& path,
                   std::string* error) {
  bool ok = true;
  switch (f.kind) {
    case FieldKind::kU8:
      ok = DecodeInteger<uint8_t>(v, p);
      break;
    case FieldKind::kU16:
      ok = DecodeInteger<uint16_t>(v, p);
      break;
    case FieldKind::kU32:
      ok = DecodeInteger<uint32_t>(v, p);
      break;
    case FieldKind::kU64:
      ok = DecodeInteger<uint64_t>(v, p);
      break;
    case FieldKind::kI8:
    case FieldKind::kChar:
      ok = DecodeInteger<int8_t>(v, p);
      break;
    case FieldKind::kI16:
      ok = DecodeInteger<int16_t>(v, p);
      break;
    case FieldKind::kI32:
      ok = DecodeInteger<int32_t>(v, p);
      break;
    case FieldKind::kI64:
      ok = DecodeInteger<int64_t>(v, p);
      break;
    case FieldKind::kF32:
      ok = DecodeFloat<float>(v, p);
      break;
    case FieldKind::kF64:
      ok = DecodeFloat<double>(v, p);
      break;
    case FieldKind::kStruct:
      return DecodeStruct(*f.sub, v, p, path, error);
  }
  if (!ok) *error = path + ": expected a " + std::string(ToString(f.kind)) + " value";
  return ok;
}

}  // namespace

void EncodeJson(const MessageLayout& layout, const void* bytes, std::string* out) {
  EncodeStruct(*layout.layout, static_cast<const unsigned char*>(bytes), out);
}

std::string EncodeJson(const MessageLayout& layout, const void* bytes) {
  std::string s;
  s.reserve(layout.size * 3);
  EncodeJson(layout, bytes, &s);
  return s;
}

std::string JsonSchema(const MessageLayout& m) {
  Json schema = {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                 {"title", m.type_name},
                 {"description", std::string("locomanip shared-memory message ") + m.type_name + " v" +
                                     std::to_string(m.version) + ", " + std::to_string(m.size) +
                                     " bytes; generated from the field tables of record/"},
                 {"x-version", m.version},
                 {"x-size", m.size},
                 {"x-layout-hash", LayoutHashText(m.layout_hash)}};
  StructMembers(*m.layout, &schema);
  return DumpJson(schema);
}

bool DecodeJson(const MessageLayout& layout, const Json& json, std::string* out, std::string* error) {
  out->assign(layout.size, '\0');
  return DecodeStruct(*layout.layout, json, reinterpret_cast<unsigned char*>(out->data()), "", error);
}

std::string LayoutHashText(uint64_t hash) {
  char b[24];
  std::snprintf(b, sizeof(b), "0x%016llx", static_cast<unsigned long long>(hash));
  return b;
}

void FlattenJson(const Json& v, const std::string& prefix,
                 std::vector<std::pair<std::string, std::string>>* out) {
  switch (v.type()) {
    case Json::value_t::object:
      for (auto m = v.begin(); m != v.end(); ++m)
        FlattenJson(m.value(), prefix.empty() ? m.key() : prefix + "." + m.key(), out);
      break;
    case Json::value_t::array:
      for (std::size_t i = 0; i < v.size(); ++i)
        FlattenJson(v[i], prefix + "[" + std::to_string(i) + "]", out);
      break;
    case Json::value_t::null:
    case Json::value_t::discarded:
      out->emplace_back(prefix, "");
      break;
    case Json::value_t::string:
      out->emplace_back(prefix, v.get_ref<const std::string&>());
      break;
    default:  // booleans, numbers, binary
      out->emplace_back(prefix, DumpJson(v));
  }
}

}  // namespace locomanip::record
