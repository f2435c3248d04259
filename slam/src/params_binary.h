// Binary form of the parameter structs for map state files, driven by the structs' Visit().
#pragma once

#include <string>
#include <vector>

#include "ratslam/params.h"
#include "ratslam/serialization.h"

namespace ratslam {

class BinaryParamWriter {
 public:
  explicit BinaryParamWriter(BinaryWriter& w) : w_(w) {}
  template <class T>
  void operator()(const char* name, T& value, const char*) {
    w_.WriteString(name);
    if constexpr (std::is_same_v<T, std::string>) {
      w_.WriteString(value);
    } else if constexpr (std::is_same_v<T, bool>) {
      w_.Write<uint8_t>(value ? 1 : 0);
    } else {
      w_.Write(value);
    }
  }
  template <class S>
  void Group(const char* name, S& s) {
    w_.WriteString(name);
    s.Visit(*this);
  }
  template <class S>
  void List(const char* name, std::vector<S>& list, const char*) {
    w_.WriteString(name);
    w_.Write<uint64_t>(list.size());
    for (S& s : list) s.Visit(*this);
  }

 private:
  BinaryWriter& w_;
};

class BinaryParamReader {
 public:
  explicit BinaryParamReader(BinaryReader& r) : r_(r) {}
  template <class T>
  void operator()(const char* name, T& value, const char*) {
    Expect(name);
    if constexpr (std::is_same_v<T, std::string>) {
      value = r_.ReadString();
    } else if constexpr (std::is_same_v<T, bool>) {
      value = r_.Read<uint8_t>() != 0;
    } else {
      value = r_.Read<T>();
    }
  }
  template <class S>
  void Group(const char* name, S& s) {
    Expect(name);
    s.Visit(*this);
  }
  template <class S>
  void List(const char* name, std::vector<S>& list, const char*) {
    Expect(name);
    list.assign(r_.Count(64), S{});
    for (S& s : list) s.Visit(*this);
  }

 private:
  void Expect(const char* name) {
    if (r_.ReadString() != name) {
      throw std::runtime_error(std::string("map state: parameter list differs at '") + name + "'");
    }
  }
  BinaryReader& r_;
};

inline void WriteParams(BinaryWriter& w, PipelineParams& p) {
  BinaryParamWriter v(w);
  p.Visit(v);
}
inline void ReadParams(BinaryReader& r, PipelineParams& p) {
  BinaryParamReader v(r);
  p.Visit(v);
}

}  // namespace ratslam
