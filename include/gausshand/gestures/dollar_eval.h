// Evaluation of the $1 recognizer on the logs of its paper (Wobbrock, Wilson, Li, UIST 2007;
// shared/data/gestures/dollar1/: subjects sXX with fast/, medium/, slow/ folders of XML
// files <Gesture Name="star01" Subject="2" Speed="medium" ...><Point X= Y= T= />...).
// User-dependent protocol as in the paper: for one subject and one speed, draw E templates
// per gesture at random, recognize one further random sample of each gesture against them;
// repeat; accuracy = correct / tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/gestures/dollar.h"

namespace gausshand {

struct DollarLogSample {
  std::string gesture;  // Name without its trailing repetition number ("star")
  int subject = 0;
  std::string speed;    // "fast", "medium", "slow"
  Stroke points;        // pixels, y down
  std::string path;
};

// Reads one log file; errors name the file and the problem.
Status LoadDollarLogFile(const std::string& path, DollarLogSample* sample);
// Reads every *.xml file below `dir` (sorted by path). Fails when none is found.
Status LoadDollarLogs(const std::string& dir, std::vector<DollarLogSample>* samples);

struct DollarEvalOptions {
  std::vector<int> templates_per_gesture = {1, 3};  // E values to evaluate
  int repetitions = 20;                             // random draws per subject, speed and E
  uint32_t seed = 1;
  DollarOptions dollar;

  bool IsValid(std::string* error) const;
};

struct DollarEvalRow {
  int subject = 0;
  int templates_per_gesture = 0;
  int tests = 0;
  int correct = 0;
  double accuracy() const { return tests > 0 ? static_cast<double>(correct) / tests : 0.0; }
};

struct DollarEvalReport {
  std::vector<DollarEvalRow> rows;  // per subject and E, subjects ascending
  // Mean over subjects of the per-subject accuracy, one per templates_per_gesture entry.
  std::vector<double> mean_accuracy;
  std::string Table() const;  // Markdown table
};

DollarEvalReport EvaluateDollarUserDependent(const std::vector<DollarLogSample>& samples,
                                             const DollarEvalOptions& options);

}  // namespace gausshand
