// ValueFileStream (value_file.hpp): which arrays of the skeleton are
// written, and the writer behind them (one process, or every rank of a
// distributed solve).
#include "runtime/io/value_file.hpp"
#include "runtime/io/output_target.hpp"
#include "runtime/io/value_file_layout.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hjc::rt {

ValueFileStream::ValueFileStream(const std::string& path, const ValueFile& skeleton) : path_(path) {
  validate_axes(path, skeleton);
  std::string target;
  try {
    target = output_target(path, /*force=*/true);  // never a device or a folder; through a link to its file
  } catch (const OutputTargetError& e) {
    throw ValueFileError(fmt::format("{}; not written", e.what()));
  }
  with_errors_ = skeleton.error.has_value();
  for (const auto& st : skeleton.stages) {
    std::vector<double> ts;
    for (const auto& sn : st.snapshots) ts.push_back(sn.time);
    if (!std::is_sorted(ts.begin(), ts.end()))
      throw ValueFileError(fmt::format("{}: not written: stage {}'s snapshot times are not ascending", path, st.name));
    written_.emplace_back(ts.size(), false);
    errors_written_.emplace_back(with_errors_ ? ts.size() : 0, false);
    times_.push_back(std::move(ts));
  }
  if (skeleton.piece && with_errors_)
    throw ValueFileError(fmt::format("{}: not written: a distributed solve's file holds no error estimate", path));
  if (skeleton.piece) {
#ifdef HJC_WITH_MPI
    impl_ = open_parallel_stream(target, skeleton);
#else
    throw ValueFileError(fmt::format("{}: not written: a distributed solve's piece needs hjc built with MPI", path));
#endif
  } else {
    impl_ = open_serial_stream(target, skeleton);
  }
}

ValueFileStream::~ValueFileStream() = default;

std::size_t ValueFileStream::row_of(std::size_t stage, double time) const {
  if (stage >= times_.size())
    throw std::logic_error(fmt::format("{}: no stage {} in the file's layout", path_, stage));
  const auto& ts = times_[stage];
  for (std::size_t j = 0; j < ts.size(); ++j)
    if (std::abs(ts[j] - time) <= 1e-9) return j;
  throw std::logic_error(fmt::format("{}: stage {} has no snapshot at t = {} in the file's layout", path_, stage, time));
}

void ValueFileStream::write_snapshot(std::size_t stage, double time, const double* values) {
  const std::size_t row = row_of(stage, time);
  impl_->write(stage, {row}, {values});
  written_[stage][row] = true;
}

void ValueFileStream::write_answer(const double* values) {
  impl_->write(kAnswerDataset, {0}, {values});
  answer_written_ = true;
}

void ValueFileStream::write_snapshot_errors(std::size_t stage, double time, const double* errors) {
  if (!with_errors_) throw std::logic_error(fmt::format("{}: the file's layout has no error arrays", path_));
  const std::size_t row = row_of(stage, time);
  impl_->write_errors(stage, {row}, {errors});
  errors_written_[stage][row] = true;
}

void ValueFileStream::write_snapshot(std::size_t stage, double time, const double* values, const double* errors) {
  if (!with_errors_) throw std::logic_error(fmt::format("{}: the file's layout has no error arrays", path_));
  const std::size_t row = row_of(stage, time);
  impl_->write_with_errors(stage, {row}, {values}, {errors});
  written_[stage][row] = true;
  errors_written_[stage][row] = true;
}

void ValueFileStream::write_answer(const double* values, const double* errors) {
  if (!with_errors_) throw std::logic_error(fmt::format("{}: the file's layout has no error arrays", path_));
  impl_->write_with_errors(kAnswerDataset, {0}, {values}, {errors});
  answer_written_ = true;
  answer_errors_written_ = true;
}

void ValueFileStream::write_answer_errors(const double* errors) {
  if (!with_errors_) throw std::logic_error(fmt::format("{}: the file's layout has no error arrays", path_));
  impl_->write_errors(kAnswerDataset, {0}, {errors});
  answer_errors_written_ = true;
}

bool ValueFileStream::written(std::size_t stage, double time) const { return written_[stage][row_of(stage, time)]; }

void ValueFileStream::write_convergence(std::size_t stage, const StageConvergence& c) {
  if (stage >= times_.size()) throw std::logic_error(fmt::format("{}: no stage {}", path_, stage));
  impl_->write_convergence(stage, c);
}

void ValueFileStream::write_residual(std::size_t stage, const double* residual) {
  if (stage >= times_.size()) throw std::logic_error(fmt::format("{}: no stage {}", path_, stage));
  impl_->write_residual(stage, residual);
}

void ValueFileStream::commit(const std::function<bool()>& stop_requested) {
  if (committed_) throw std::logic_error(fmt::format("{}: committed twice", path_));
  if (!answer_written_) throw std::logic_error(fmt::format("{}: the answer was not written", path_));
  for (std::size_t i = 0; i < written_.size(); ++i)
    for (std::size_t j = 0; j < written_[i].size(); ++j)
      if (!written_[i][j])
        throw std::logic_error(fmt::format("{}: stage {}'s snapshot at t = {} was not written", path_, i, times_[i][j]));
  if (with_errors_ && !answer_errors_written_)
    throw std::logic_error(fmt::format("{}: the answer's error estimate was not written", path_));
  for (std::size_t i = 0; i < errors_written_.size(); ++i)
    for (std::size_t j = 0; j < errors_written_[i].size(); ++j)
      if (!errors_written_[i][j])
        throw std::logic_error(
            fmt::format("{}: stage {}'s error estimate at t = {} was not written", path_, i, times_[i][j]));
  impl_->commit(stop_requested);
  committed_ = true;
}

}  // namespace hjc::rt
