// The rows a data_fit block compares with, parsed once and shared read-only by every instance that
// reads the same file with the same columns (one instance per worker thread): a 200 MB file with
// 2 threads took 1.2 GB when each worker parsed its own copy. The cache holds weak references, so
// the data lives as long as a run's instances do; the file's size and time stamp are part of the
// key, so an edited file is read again by the next run in the same process (Python).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

struct FitData {
  std::vector<double> time, data;  // data row-major, one value per compared column per row
  std::vector<int> lines;          // file line of each row
  std::vector<std::string> columns;
};

inline std::shared_ptr<const FitData> SharedFitData(const std::string& key_text,
                                                    const std::function<FitData()>& parse) {
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const FitData>> cache;
  std::lock_guard<std::mutex> lock(mutex);  // one parse, while the other workers wait for it
  std::shared_ptr<const FitData> held = cache[key_text].lock();
  if (held) return held;
  held = std::make_shared<const FitData>(parse());
  cache[key_text] = held;
  return held;
}

// The key: the file's path, size and time stamp, and the columns chosen from it.
inline std::string FitDataKey(const std::string& file, const std::string& time_column, const std::string& columns,
                              int n_signals) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  const auto stamp = std::filesystem::last_write_time(file, ec).time_since_epoch().count();
  return file + '\n' + std::to_string(ec ? 0 : size) + '\n' + std::to_string(stamp) + '\n' + time_column + '\n' +
         columns + '\n' + std::to_string(n_signals);
}
