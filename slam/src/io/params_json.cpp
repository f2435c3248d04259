#include "ratslam/io/params_json.h"

#include <fstream>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace ratslam {
namespace {

using nlohmann::json;

class ToJsonVisitor {
 public:
  explicit ToJsonVisitor(json* out) : out_(out) {}
  template <class T>
  void operator()(const char* name, T& value, const char*) {
    (*out_)[name] = value;
  }
  template <class S>
  void Group(const char* name, S& s) {
    ToJsonVisitor sub(&(*out_)[name]);
    s.Visit(sub);
  }
  // One string, not an array: whoever passes the parameters on (scenario files) needs to know
  // only objects and scalars.
  void List(const char* name, std::vector<SensorSpec>& list, const char*) {
    (*out_)[name] = FormatSensors(list);
  }

 private:
  json* out_;
};

class FromJsonVisitor {
 public:
  FromJsonVisitor(const json& in, std::string path, std::string source)
      : in_(in), path_(std::move(path)), source_(std::move(source)) {}

  template <class T>
  void operator()(const char* name, T& value, const char*) {
    known_.insert(name);
    auto it = in_.find(name);
    if (it == in_.end()) return;
    const std::string field = path_ + name;
    if constexpr (std::is_same_v<T, bool>) {
      if (!it->is_boolean()) Fail(field, "must be true or false");
      value = it->template get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!it->is_number_integer()) Fail(field, "must be an integer");
      const auto wide = it->template get<long long>();
      if (wide < std::numeric_limits<T>::min() || wide > std::numeric_limits<T>::max() ||
          (it->is_number_unsigned() && it->template get<unsigned long long>() >
                                           static_cast<unsigned long long>(std::numeric_limits<T>::max()))) {
        Fail(field, "is out of range");
      }
      value = static_cast<T>(wide);
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!it->is_number()) Fail(field, "must be a number");
      value = it->template get<T>();
    } else {
      if (!it->is_string()) Fail(field, "must be a string");
      value = it->template get<std::string>();
    }
  }
  template <class S>
  void Group(const char* name, S& s) {
    known_.insert(name);
    auto it = in_.find(name);
    if (it == in_.end()) return;
    if (!it->is_object()) Fail(path_ + name, "must be an object");
    FromJsonVisitor sub(*it, path_ + name + ".", source_);
    s.Visit(sub);
    sub.RejectUnknown();
  }
  // A string (FormatSensors) or an array of objects replaces the whole list, each array element
  // starting from the element type's defaults. An object changes elements in place, addressed by
  // index or by their "name" field, which is what "--set fusion.sensors.laser.sthresh=0.1" makes.
  template <class S>
  void List(const char* name, std::vector<S>& list, const char*) {
    known_.insert(name);
    auto it = in_.find(name);
    if (it == in_.end()) return;
    const std::string field = path_ + name;
    if (it->is_string()) {
      try {
        list = ParseSensors(it->template get<std::string>());
      } catch (const std::invalid_argument& e) {
        Fail(field, e.what());
      }
    } else if (it->is_array()) {
      std::vector<S> fresh;
      for (size_t i = 0; i < it->size(); ++i) {
        const json& item = (*it)[i];
        const std::string item_field = field + "." + std::to_string(i);
        if (!item.is_object()) Fail(item_field, "must be an object");
        S s{};
        FromJsonVisitor sub(item, item_field + ".", source_);
        s.Visit(sub);
        sub.RejectUnknown();
        fresh.push_back(std::move(s));
      }
      list = std::move(fresh);
    } else if (it->is_object()) {
      for (auto el = it->begin(); el != it->end(); ++el) {
        const std::string item_field = field + "." + el.key();
        if (!el->is_object()) Fail(item_field, "must be an object");
        S* target = Find(list, el.key());
        if (!target) {
          Fail(item_field, "names no element (" + std::to_string(list.size()) +
                               " listed; use an index or a name)");
        }
        FromJsonVisitor sub(*el, item_field + ".", source_);
        target->Visit(sub);
        sub.RejectUnknown();
      }
    } else {
      Fail(field, "must be a string name:length:sthresh:max_reading,..., an array of objects, or an "
                  "object keyed by index or name");
    }
  }
  void RejectUnknown() const {
    for (auto it = in_.begin(); it != in_.end(); ++it) {
      if (!known_.count(it.key())) Fail(path_ + it.key(), "is not a known parameter");
    }
  }

 private:
  template <class S>
  static S* Find(std::vector<S>& list, const std::string& key) {
    if (!key.empty() && key.find_first_not_of("0123456789") == std::string::npos) {
      const size_t i = key.size() > 9 ? list.size() : std::stoul(key);
      return i < list.size() ? &list[i] : nullptr;
    }
    for (S& s : list) {
      if (s.name == key) return &s;
    }
    return nullptr;
  }
  [[noreturn]] void Fail(const std::string& field, const std::string& problem) const {
    throw std::invalid_argument(source_ + ": " + field + " " + problem);
  }
  const json& in_;
  std::string path_, source_;
  std::set<std::string> known_;
};

class TextVisitor {
 public:
  explicit TextVisitor(std::ostringstream* out) : out_(out) {}
  template <class T>
  void operator()(const char* name, T& value, const char* doc) {
    std::ostringstream line;
    line << prefix_ << name << " = ";
    if constexpr (std::is_same_v<T, bool>) {
      line << (value ? "true" : "false");
    } else if constexpr (std::is_floating_point_v<T>) {
      line << std::setprecision(10) << value;
    } else {
      line << value;
    }
    *out_ << std::left << std::setw(48) << line.str() << " # " << doc << "\n";
  }
  template <class S>
  void Group(const char* name, S& s) {
    const std::string saved = prefix_;
    prefix_ += std::string(name) + ".";
    s.Visit(*this);
    prefix_ = saved;
  }
  void List(const char* name, std::vector<SensorSpec>& list, const char* doc) {
    *out_ << std::left << std::setw(48) << (prefix_ + name + " = " + FormatSensors(list)) << " # "
          << doc << " (name:length:sthresh:max_reading,...)\n";
  }

 private:
  std::ostringstream* out_;
  std::string prefix_;
};

}  // namespace

// Every field of a parameter struct, by its Visit() list (a copy: Visit takes non-const fields).
template <class P>
json FieldsToJson(P p) {
  json out = json::object();
  ToJsonVisitor v(&out);
  p.Visit(v);
  return out;
}

json ToJson(const PipelineParams& params) { return FieldsToJson(params); }

void ApplyJson(const json& j, PipelineParams* params, const std::string& source) {
  if (!j.is_object()) throw std::invalid_argument(source + ": parameters must be a JSON object");
  PipelineParams p = *params;
  if (auto it = j.find("preset"); it != j.end()) {
    if (!it->is_string()) throw std::invalid_argument(source + ": preset must be a string");
    try {
      p = PresetByName(it->get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(source + ": " + e.what());
    }
  }
  FromJsonVisitor v(j, "", source);
  p.Visit(v);
  v.RejectUnknown();
  try {
    Validate(p);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  *params = p;
}

json ParseJsonStrict(const std::string& text, const std::string& source) {
  // One set of keys per open object; `path` names where a repeated key sits.
  std::vector<std::set<std::string>> keys;
  std::vector<std::string> path;
  std::string duplicate;
  const json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: keys.emplace_back(); path.emplace_back(); break;
      case json::parse_event_t::object_end: keys.pop_back(); path.pop_back(); break;
      case json::parse_event_t::key: {
        const std::string k = parsed.get<std::string>();
        if (!keys.back().insert(k).second && duplicate.empty()) {
          std::string where;  // the enclosing objects' keys (the last entry is this object's own)
          for (size_t i = 0; i + 1 < path.size(); ++i) where += path[i].empty() ? "" : path[i] + ".";
          duplicate = where + k;
        }
        path.back() = k;
        break;
      }
      default: break;
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text, check);
  } catch (const json::parse_error& e) {
    // "[json.exception.parse_error.101] parse error at line 1, column 2: ..." -> from "line".
    std::string what = e.what();
    const auto at = what.find("at line");
    throw std::invalid_argument(source + ": not valid JSON: " + (at == std::string::npos ? what : what.substr(at + 3)));
  }
  if (!duplicate.empty()) throw std::invalid_argument(source + ": key '" + duplicate + "' appears twice");
  return j;
}

json ReadJsonFile(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::invalid_argument(file + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseJsonStrict(text.str(), file);
}

void ApplyOverride(const std::string& assignment, PipelineParams* params) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw std::invalid_argument("--set " + assignment + ": expected group.field=value");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) value = text;
  json j = json::object();
  json* node = &j;
  std::stringstream parts(key);
  std::string part, last;
  std::vector<std::string> names;
  while (std::getline(parts, part, '.')) names.push_back(part);
  for (size_t i = 0; i + 1 < names.size(); ++i) node = &(*node)[names[i]];
  (*node)[names.back()] = value;
  ApplyJson(j, params, "--set " + assignment);
}

json ToJson(const SeqSlamParams& params) { return FieldsToJson(params); }

void ApplyOverride(const std::string& assignment, SeqSlamParams* params) {
  const auto eq = assignment.find('=');
  std::string key = eq == std::string::npos ? "" : assignment.substr(0, eq);
  if (key.rfind("seqslam.", 0) == 0) key = key.substr(8);
  if (key.empty() || key.find('.') != std::string::npos) {
    throw std::invalid_argument("--set " + assignment + ": expected seqslam.field=value");
  }
  const std::string text = assignment.substr(eq + 1);
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) value = text;
  const std::string source = "--set " + assignment;
  SeqSlamParams p = *params;
  json j = json::object();
  j[key] = value;
  FromJsonVisitor v(j, "seqslam.", source);
  p.Visit(v);
  v.RejectUnknown();
  try {
    SeqSlam check(p);  // its validation names the field
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  *params = p;
}

std::string ToText(const PipelineParams& params) {
  PipelineParams p = params;
  std::ostringstream out;
  TextVisitor v(&out);
  p.Visit(v);
  return out.str();
}

}  // namespace ratslam
