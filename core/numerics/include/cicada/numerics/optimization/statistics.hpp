// Summary statistics and t-tests for comparing methods over repeated runs (the thesis's Tables
// 4-6 and 13-15 report mean, standard deviation, best and p-values).
#pragma once

#include <vector>

namespace cicada::numerics {

struct Summary {
  long n = 0;
  double mean = 0, std = 0;  // std: sample standard deviation (n - 1)
  double best = 0, worst = 0, median = 0;
};

Summary Summarise(const std::vector<double>& x);  // best = min, worst = max

struct TTest {
  double t = 0;      // statistic, mean(a) - mean(b) (or - mu) over its standard error
  double df = 0;     // degrees of freedom
  double p = 1;      // two-sided p-value
  bool valid = false;  // false when a sample is too small or both variances are zero
};

// Student's two-sample t-test with pooled variance.
TTest StudentTTest(const std::vector<double>& a, const std::vector<double>& b);
// Welch's unequal-variance t-test with the Welch–Satterthwaite degrees of freedom.
TTest WelchTTest(const std::vector<double>& a, const std::vector<double>& b);
// One-sample t-test of H0: the values in a come from a normal distribution with mean mu;
// t = (mean(a) - mu) / (s / sqrt(n)), df = n - 1. Invalid for n < 2 or zero spread. (Thesis
// section 5.2.5 tests COOP-PSO's runs against the fitness of the fixed PID this way.)
TTest OneSampleTTest(const std::vector<double>& a, double mu);

}  // namespace cicada::numerics
