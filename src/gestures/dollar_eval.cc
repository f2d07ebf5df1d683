#include "gausshand/gestures/dollar_eval.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "gausshand/core/file_util.h"

namespace gausshand {
namespace {

// Value of attribute `name` inside the tag text, or false when absent.
bool Attribute(const std::string& tag, const std::string& name, std::string* value) {
  const std::string key = " " + name + "=\"";
  const size_t p = tag.find(key);
  if (p == std::string::npos) return false;
  const size_t start = p + key.size();
  const size_t end = tag.find('"', start);
  if (end == std::string::npos) return false;
  *value = tag.substr(start, end - start);
  return true;
}

bool ParseDouble(const std::string& s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && std::isfinite(*v);
}

}  // namespace

Status LoadDollarLogFile(const std::string& path, DollarLogSample* sample) {
  GH_CHECK(sample != nullptr, "sample output is null");
  std::string text;
  GH_RETURN_IF_ERROR(ReadFile(path, &text));
  const size_t g = text.find("<Gesture ");
  if (g == std::string::npos) return Status::Error(path + ": no <Gesture> element");
  const std::string tag = text.substr(g, text.find('>', g) - g);
  DollarLogSample s;
  s.path = path;
  std::string name, subject;
  if (!Attribute(tag, "Name", &name) || name.empty())
    return Status::Error(path + ": Gesture.Name: missing");
  while (!name.empty() && std::isdigit(static_cast<unsigned char>(name.back()))) name.pop_back();
  s.gesture = name;
  if (!Attribute(tag, "Subject", &subject)) return Status::Error(path + ": Gesture.Subject: missing");
  s.subject = std::atoi(subject.c_str());
  Attribute(tag, "Speed", &s.speed);
  size_t pos = g;
  while ((pos = text.find("<Point ", pos)) != std::string::npos) {
    const size_t end = text.find('>', pos);
    if (end == std::string::npos) return Status::Error(path + ": unterminated <Point>");
    const std::string pt = text.substr(pos, end - pos);
    std::string xs, ys;
    double x, y;
    if (!Attribute(pt, "X", &xs) || !Attribute(pt, "Y", &ys) || !ParseDouble(xs, &x) ||
        !ParseDouble(ys, &y))
      return Status::Error(path + ": Point " + std::to_string(s.points.size()) +
                           ": X/Y missing or not a number");
    s.points.emplace_back(x, y);
    pos = end;
  }
  if (s.points.size() < 2) return Status::Error(path + ": fewer than 2 points");
  *sample = std::move(s);
  return Status::Ok();
}

Status LoadDollarLogs(const std::string& dir, std::vector<DollarLogSample>* samples) {
  GH_CHECK(samples != nullptr, "samples output is null");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return Status::Error(dir + ": not a folder");
  std::vector<std::string> files;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file() && it->path().extension() == ".xml")
      files.push_back(it->path().string());
  }
  if (ec) return Status::Error(dir + ": cannot list: " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) return Status::Error(dir + ": no .xml gesture logs found");
  samples->clear();
  for (const std::string& f : files) {
    DollarLogSample s;
    GH_RETURN_IF_ERROR(LoadDollarLogFile(f, &s));
    samples->push_back(std::move(s));
  }
  return Status::Ok();
}

bool DollarEvalOptions::IsValid(std::string* error) const {
  if (templates_per_gesture.empty()) return Invalid(error, "templates_per_gesture is empty");
  for (int e : templates_per_gesture)
    if (e < 1) return Invalid(error, "templates_per_gesture entries must be >= 1");
  if (repetitions < 1) return Invalid(error, "repetitions must be >= 1");
  std::string e;
  if (!dollar.IsValid(&e)) return Invalid(error, "dollar." + e);
  return true;
}

DollarEvalReport EvaluateDollarUserDependent(const std::vector<DollarLogSample>& samples,
                                             const DollarEvalOptions& options) {
  std::string error;
  GH_CHECK(options.IsValid(&error), error);
  // subject -> speed -> gesture -> sample indices
  std::map<int, std::map<std::string, std::map<std::string, std::vector<int>>>> groups;
  for (size_t i = 0; i < samples.size(); ++i)
    groups[samples[i].subject][samples[i].speed][samples[i].gesture].push_back(static_cast<int>(i));
  std::mt19937 rng(options.seed);
  DollarEvalReport report;
  report.mean_accuracy.assign(options.templates_per_gesture.size(), 0.0);
  for (const auto& [subject, speeds] : groups) {
    for (size_t e = 0; e < options.templates_per_gesture.size(); ++e) {
      const int num_templates = options.templates_per_gesture[e];
      DollarEvalRow row;
      row.subject = subject;
      row.templates_per_gesture = num_templates;
      for (const auto& [speed, gestures] : speeds) {
        for (int r = 0; r < options.repetitions; ++r) {
          DollarRecognizer recognizer(options.dollar);
          std::vector<std::pair<std::string, int>> candidates;
          for (const auto& [gesture, indices] : gestures) {
            if (static_cast<int>(indices.size()) < num_templates + 1) continue;
            std::vector<int> order = indices;
            std::shuffle(order.begin(), order.end(), rng);
            for (int t = 0; t < num_templates; ++t) {
              Status st = recognizer.AddTemplate(gesture, samples[order[t]].points);
              (void)st;  // a degenerate log sample is simply not a template
            }
            std::uniform_int_distribution<int> pick(num_templates,
                                                    static_cast<int>(order.size()) - 1);
            candidates.emplace_back(gesture, order[pick(rng)]);
          }
          for (const auto& [gesture, index] : candidates) {
            const DollarResult result = recognizer.Recognize(samples[index].points);
            ++row.tests;
            if (result.name == gesture) ++row.correct;
          }
        }
      }
      report.rows.push_back(row);
      report.mean_accuracy[e] += row.accuracy() / static_cast<double>(groups.size());
    }
  }
  return report;
}

std::string DollarEvalReport::Table() const {
  std::set<int> subjects;
  std::vector<int> es;
  for (const auto& r : rows) {
    subjects.insert(r.subject);
    if (std::find(es.begin(), es.end(), r.templates_per_gesture) == es.end())
      es.push_back(r.templates_per_gesture);
  }
  std::ostringstream out;
  out << "| subject |";
  for (int e : es) out << " " << e << " template" << (e > 1 ? "s" : "") << " |";
  out << "\n|---|";
  for (size_t i = 0; i < es.size(); ++i) out << "---|";
  out << "\n";
  char buf[64];
  for (int s : subjects) {
    out << "| s" << (s < 10 ? "0" : "") << s << " |";
    for (int e : es) {
      for (const auto& r : rows) {
        if (r.subject == s && r.templates_per_gesture == e) {
          std::snprintf(buf, sizeof(buf), " %.2f %% (%d/%d) |", 100.0 * r.accuracy(), r.correct,
                        r.tests);
          out << buf;
        }
      }
    }
    out << "\n";
  }
  out << "| mean |";
  for (double m : mean_accuracy) {
    std::snprintf(buf, sizeof(buf), " %.2f %% |", 100.0 * m);
    out << buf;
  }
  out << "\n";
  return out.str();
}

}  // namespace gausshand
