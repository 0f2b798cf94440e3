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
  }
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, r.ptr);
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

void SchemaOfElement(const FieldDesc& f, std::string* out);

void SchemaOfStruct(const StructLayout& s, std::string* out, bool top, const MessageLayout* m) {
  *out += "{";
  if (top) {
    *out += "\"$schema\":\"https://json-schema.org/draft/2020-12/schema\",\"title\":";
    AppendJsonString(out, m->type_name);
    *out += ",\"description\":";
    AppendJsonString(out, std::string("locomanip shared-memory message ") + m->type_name + " v" +
                              std::to_string(m->version) + ", " + std::to_string(m->size) +
                              " bytes; generated from the field tables of record/");
    *out += ",\"x-version\":" + std::to_string(m->version) + ",\"x-size\":" + std::to_string(m->size) +
            ",\"x-layout-hash\":\"" + LayoutHashText(m->layout_hash) + "\",";
  } else {
    *out += "\"title\":";
    AppendJsonString(out, s.name);
    *out += ",";
  }
  *out += "\"type\":\"object\",\"properties\":{";
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    if (i > 0) *out += ",";
    AppendJsonString(out, f.name);
    *out += ":";
    std::string leaf;
    SchemaOfElement(f, &leaf);
    const uint32_t array_dims = f.kind == FieldKind::kChar && f.rank > 0 ? f.rank - 1 : f.rank;
    std::string wrapped = leaf;
    for (int d = static_cast<int>(array_dims) - 1; d >= 0; --d)
      wrapped = "{\"type\":\"array\",\"minItems\":" + std::to_string(f.dims[d]) +
                ",\"maxItems\":" + std::to_string(f.dims[d]) + ",\"items\":" + wrapped + "}";
    // Annotate the outermost schema of the field with its C type and offset.
    wrapped.pop_back();
    wrapped += ",\"x-ctype\":\"" + std::string(f.kind == FieldKind::kStruct ? f.sub->name : ToString(f.kind));
    for (uint32_t d = 0; d < f.rank; ++d) wrapped += "[" + std::to_string(f.dims[d]) + "]";
    wrapped += "\",\"x-offset\":" + std::to_string(f.offset) + "}";
    *out += wrapped;
  }
  *out += "},\"required\":[";
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    if (i > 0) *out += ",";
    AppendJsonString(out, s.fields[i].name);
  }
  *out += "]}";
}

void SchemaOfElement(const FieldDesc& f, std::string* out) {
  switch (f.kind) {
    case FieldKind::kF32:
    case FieldKind::kF64:
      *out += "{\"type\":[\"number\",\"null\"]}";
      break;
    case FieldKind::kChar:
      *out +=
          "{\"type\":\"string\",\"maxLength\":" + std::to_string(f.rank > 0 ? f.dims[f.rank - 1] : 1) + "}";
      break;
    case FieldKind::kStruct:
      SchemaOfStruct(*f.sub, out, false, nullptr);
      break;
    default: {
      const bool is_signed = f.kind == FieldKind::kI8 || f.kind == FieldKind::kI16 ||
                             f.kind == FieldKind::kI32 || f.kind == FieldKind::kI64;
      const unsigned bits = f.elem_size * 8;
      std::string lo = is_signed ? "-" + std::to_string(1ull << (bits - 1)) : "0";
      std::string hi = is_signed ? std::to_string((1ull << (bits - 1)) - 1)
                                 : (bits == 64 ? std::to_string(std::numeric_limits<uint64_t>::max())
                                               : std::to_string((1ull << bits) - 1));
      *out += "{\"type\":\"integer\",\"minimum\":" + lo + ",\"maximum\":" + hi + "}";
    }
  }
}

// ---- decoding ----

template <class T>
bool ParseInteger(const JsonValue& v, T* out) {
  if (v.kind() != JsonValue::Kind::kNumber) return false;
  const std::string& t = v.text();
  const auto r = std::from_chars(t.data(), t.data() + t.size(), *out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

template <class T>
void Store(unsigned char* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

bool DecodeElement(const FieldDesc& f, const JsonValue& v, unsigned char* p, const std::string& path,
                   std::string* error);

bool DecodeStruct(const StructLayout& s, const JsonValue& v, unsigned char* base, const std::string& path,
                  std::string* error) {
  if (v.kind() != JsonValue::Kind::kObject) {
    *error = (path.empty() ? std::string("message") : path) + ": expected an object";
    return false;
  }
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    const std::string fpath = path.empty() ? f.name : path + "." + f.name;
    const JsonValue* m = v.Find(f.name);
    if (m == nullptr) {
      *error = fpath + ": missing";
      return false;
    }
    unsigned char* p = base + f.offset;
    if (f.kind == FieldKind::kChar) {
      const uint32_t len = f.rank > 0 ? f.dims[f.rank - 1] : 1;
      const uint32_t texts = f.elements() / len;
      std::vector<const JsonValue*> items;
      if (f.rank > 1) {
        if (m->kind() != JsonValue::Kind::kArray || m->array().size() != texts) {
          *error = fpath + ": expected an array of " + std::to_string(texts) + " strings";
          return false;
        }
        for (const auto& it : m->array()) items.push_back(&it);
      } else {
        items.push_back(m);
      }
      for (uint32_t t = 0; t < texts; ++t) {
        if (items[t]->kind() != JsonValue::Kind::kString || items[t]->text().size() > len) {
          *error = fpath + ": expected a string of at most " + std::to_string(len) + " bytes";
          return false;
        }
        std::memset(p + t * len, 0, len);
        std::memcpy(p + t * len, items[t]->text().data(), items[t]->text().size());
      }
      continue;
    }
    if (f.rank == 0) {
      if (!DecodeElement(f, *m, p, fpath, error)) return false;
      continue;
    }
    struct Walk {
      const FieldDesc& f;
      std::string* error;
      bool Dim(uint32_t d, const JsonValue& a, unsigned char* q, const std::string& at) const {
        if (a.kind() != JsonValue::Kind::kArray || a.array().size() != f.dims[d]) {
          *error = at + ": expected an array of " + std::to_string(f.dims[d]) + " elements";
          return false;
        }
        uint32_t stride = f.elem_size;
        for (uint32_t k = d + 1; k < f.rank; ++k) stride *= f.dims[k];
        for (uint32_t i = 0; i < f.dims[d]; ++i) {
          const std::string ip = at + "[" + std::to_string(i) + "]";
          const bool ok = d + 1 == f.rank ? DecodeElement(f, a.array()[i], q + i * f.elem_size, ip, error)
                                          : Dim(d + 1, a.array()[i], q + i * stride, ip);
          if (!ok) return false;
        }
        return true;
      }
    };
    if (!Walk{f, error}.Dim(0, *m, p, fpath)) return false;
  }
  return true;
}

bool DecodeElement(const FieldDesc& f, const JsonValue& v, unsigned char* p, const std::string& path,
                   std::string* error) {
  bool ok = true;
  switch (f.kind) {
    case FieldKind::kU8: {
      uint8_t x;
      ok = ParseInteger(v, &x);
      if (ok) Store(p, x);
      break;
    }
    case FieldKind::kU16: {
      uint16_t x;
      ok = ParseInteger(v, &x);
      if (ok) Store(p, x);
      break;
    }
    case FieldKind::kU32: {
      uint32_t x;
      ok = ParseInteger(v, &x);
      if (ok) Store(p, x);
      break;
    }
    case FieldKind::kU64: {
      uint64_t x;
      ok = ParseInteger(v, &x);
      if (ok) Store(p, x);
      break;
    }
    case FieldKind::kI8: {
      int8_t x;
      ok = ParseInteger(v, &x);
      if (ok) Store(p, x);
      break;
    }
    case FieldKind::kI16: {
      int16_t x;
      ok = ParseInteger(v, &x);
      if (ok) Store(p, x);
      break;
    }
    case FieldKind::kI32: {
      int32_t x;
      ok = ParseInteger(v, &x);
      if (ok) Store(p, x);
      break;
    }
    case FieldKind::kI64: {
      int64_t x;
      ok = ParseInteger(v, &x);
      if (ok) Store(p, x);
      break;
    }
    case FieldKind::kF32:
    case FieldKind::kF64: {
      if (v.is_null()) {
        if (f.kind == FieldKind::kF32)
          Store(p, std::numeric_limits<float>::quiet_NaN());
        else
          Store(p, std::numeric_limits<double>::quiet_NaN());
        break;
      }
      if (v.kind() != JsonValue::Kind::kNumber) {
        ok = false;
        break;
      }
      const std::string& t = v.text();
      if (f.kind == FieldKind::kF32) {
        float x = 0;
        const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
        ok = r.ec == std::errc();
        if (ok) Store(p, x);
      } else {
        double x = 0;
        const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
        ok = r.ec == std::errc();
        if (ok) Store(p, x);
      }
      break;
    }
    case FieldKind::kChar: {
      int8_t x;
      ok = ParseInteger(v, &x);
      if (ok) Store(p, x);
      break;
    }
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

std::string JsonSchema(const MessageLayout& layout) {
  std::string s;
  SchemaOfStruct(*layout.layout, &s, true, &layout);
  return s;
}

bool DecodeJson(const MessageLayout& layout, const JsonValue& json, std::string* out, std::string* error) {
  out->assign(layout.size, '\0');
  return DecodeStruct(*layout.layout, json, reinterpret_cast<unsigned char*>(out->data()), "", error);
}

std::string LayoutHashText(uint64_t hash) {
  char b[24];
  std::snprintf(b, sizeof(b), "0x%016llx", static_cast<unsigned long long>(hash));
  return b;
}

void FlattenJson(const JsonValue& v, const std::string& prefix,
                 std::vector<std::pair<std::string, std::string>>* out) {
  switch (v.kind()) {
    case JsonValue::Kind::kObject:
      for (const auto& [k, m] : v.object()) FlattenJson(m, prefix.empty() ? k : prefix + "." + k, out);
      break;
    case JsonValue::Kind::kArray:
      for (std::size_t i = 0; i < v.array().size(); ++i)
        FlattenJson(v.array()[i], prefix + "[" + std::to_string(i) + "]", out);
      break;
    case JsonValue::Kind::kNull:
      out->emplace_back(prefix, "");
      break;
    case JsonValue::Kind::kBool:
      out->emplace_back(prefix, v.boolean() ? "true" : "false");
      break;
    case JsonValue::Kind::kNumber:
    case JsonValue::Kind::kString:
      out->emplace_back(prefix, v.text());
      break;
  }
}

}  // namespace locomanip::record
