#pragma once
// The one-pass document reader shared by the problem readers (problem_io.cpp for version 1,
// spatial_io.cpp for version 2): JSON pointers, the values' shapes, and the diagnostics in
// document order. A reader derives from DocumentReader, reads the document with the shape
// readers below while it builds its problem, then calls finish() with the semantic rules'
// diagnostics of what it built. A value of the wrong kind is reported once, its children
// are not looked at, and the part of the problem it would have filled is marked unreliable:
// no semantic rule is then reported under it (no cascades). Not part of the public
// interface.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/json_detail.hpp"
#include "sawopt/error.hpp"

namespace sawopt::detail {

inline std::string child(const std::string& ptr, std::string_view key) {
  return ptr + "/" + pointer_token(key);
}
inline std::string child(const std::string& ptr, std::size_t index) {
  return ptr + "/" + std::to_string(index);
}
inline std::string parent(const std::string& ptr) { return ptr.substr(0, ptr.rfind('/')); }

class DocumentReader {
 protected:
  using json = nlohmann::json;

  explicit DocumentReader(std::string_view source) : source_(source) {}

  /// Every diagnostic, in document order: those reported while reading, and of `semantic`
  /// (the semantic rules' on what was built) those not under an unreliable value, each
  /// passed to `before(d)`, moved up to the nearest pointer the document has (a rule about a
  /// value it leaves out, such as a defaulted name, is reported at the object that leaves it
  /// out), passed to `after(d)`, and placed where that pointer was read.
  template <class Before, class After>
  std::vector<Diagnostic> finish(std::vector<Diagnostic> semantic, Before&& before, After&& after) {
    for (Diagnostic& d : semantic) {
      if (unreliable(d.pointer)) continue;
      before(d);
      while (!order_.count(d.pointer)) d.pointer = parent(d.pointer);
      after(d);
      d.file = source_;
      const long at = order_.at(d.pointer);
      found_.push_back({at, std::move(d)});
    }
    std::stable_sort(found_.begin(), found_.end(),
                     [](const Found& a, const Found& b) { return a.order < b.order; });
    std::vector<Diagnostic> out;
    out.reserve(found_.size());
    for (Found& f : found_) out.push_back(std::move(f.diagnostic));
    return out;
  }

  void visit(const std::string& ptr) { order_.emplace(ptr, next_++); }
  void report(std::string pointer, std::string message) {
    found_.push_back({next_++, {source_, std::move(pointer), std::move(message)}});
  }
  /// Diagnostics another reader produced (a URDF file's), placed here in the order.
  void report(const Diagnostic& d) { found_.push_back({next_++, d}); }
  /// The value at `ptr` has the wrong shape: reported, and nothing is checked under it.
  void wrong(const std::string& ptr, std::string message) {
    unreliable_.insert(ptr);
    report(ptr, std::move(message));
  }
  bool unreliable(std::string ptr) const {
    for (;;) {
      if (unreliable_.count(ptr)) return true;
      if (ptr.empty()) return false;
      ptr = parent(ptr);
    }
  }

  bool object(const json& v, const std::string& ptr) {
    visit(ptr);
    if (v.is_object()) return true;
    wrong(ptr, "must be an object, got " + show(v));
    return false;
  }

  /// The member `key` of `obj`, or nullptr (reported if it is required).
  const json* field(const json& obj, const std::string& ptr, const char* key, bool required) {
    const auto it = obj.find(key);
    if (it != obj.end()) return &*it;
    if (required) {
      unreliable_.insert(child(ptr, key));
      report(ptr, std::string("missing required key \"") + key + "\"");
    }
    return nullptr;
  }

  void unknown_keys(const json& obj, const std::string& ptr,
                    std::initializer_list<std::string_view> known) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
        report(child(ptr, it.key()), "unknown key");
      }
    }
  }

  // Each reader of a value stores it into `out` when its shape is right (and says so).
  bool number(const json& v, const std::string& ptr, double& out) {
    visit(ptr);
    if (auto problem_of = number_problem(v)) {
      wrong(ptr, std::move(*problem_of));
      return false;
    }
    out = v.get<double>();
    return true;
  }

  void string(const json& v, const std::string& ptr, std::string& out) {
    visit(ptr);
    if (!v.is_string()) {
      wrong(ptr, "must be a string, got " + show(v));
      out.clear();
      return;
    }
    out = v.get<std::string>();
  }

  /// A JSON integer of magnitude at most kMaxMagnitude (the lower bound is a semantic rule).
  void integer(const json& v, const std::string& ptr, std::optional<int>& out) {
    visit(ptr);
    if (!v.is_number_integer()) {  // also false for 2.5, 2.0, true and "2"
      wrong(ptr, "must be an integer, got " + show(v));
    } else if (v.is_number_unsigned()
                   ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(kMaxMagnitude)
                   : std::abs(v.get<double>()) > kMaxMagnitude) {
      wrong(ptr, "must be at most 1e6 in magnitude, got " + show(v));
    } else {
      out = v.get<int>();
    }
  }

  std::string source_;
  std::set<std::string> unreliable_;  // pointers whose value in the problem is not the document's
  bool semantics_ = true;             // false once the document is not a problem at all

 private:
  struct Found {
    long order;  // where in the reading it belongs
    Diagnostic diagnostic;
  };
  std::vector<Found> found_;
  std::map<std::string, long> order_;  // pointer -> when it was read
  long next_ = 0;
};

}  // namespace sawopt::detail
