// Private: how HandOutMode::Auto (distribution.hpp) chooses between even slices and chunks from
// the times measured so far. The rule alone, without the protocol, so that a test can supply the
// timings (a test cannot time ranks reliably).
//
// Each way is timed (seconds per row of its batches, an exponential average): two even batches
// first, then two in chunks, then the way in use is kept unless the other is faster by more than
// kMargin (so that the machine's drift does not flip it back and forth), trying the other again
// every kRetry-th batch (so that a change, say flights that begin to diverge, is seen). Batches
// whose even share takes under kDynamicShareSeconds always go out evenly (the caller's estimate).
#pragma once

namespace cicada::runtime {

class AutoHandOut {
 public:
  static constexpr int kTries = 2, kRetry = 16;
  static constexpr double kMargin = 0.03;

  // Before a batch: in chunks? share_seconds: rank 0's estimate of one rank's even share of
  // the batch (< 0: not yet known); short shares always go out evenly.
  bool ChunksNext(double share_seconds, double short_share_seconds) {
    if (share_seconds < 0 || share_seconds < short_share_seconds) return false;
    if (even_.batches < kTries) return false;
    if (chunks_.batches < kTries) return true;
    const double now = in_chunks_ ? chunks_.seconds_per_row : even_.seconds_per_row;
    const double other = in_chunks_ ? even_.seconds_per_row : chunks_.seconds_per_row;
    if (other < (1 - kMargin) * now) in_chunks_ = !in_chunks_;
    return ++batches_ % kRetry == 0 ? !in_chunks_ : in_chunks_;
  }
  // After a batch: it went out in chunks (or evenly) and took `per_row` wall seconds per row.
  void Record(bool chunks, double per_row) {
    WayTime& way = chunks ? chunks_ : even_;
    way.seconds_per_row = way.batches++ == 0 ? per_row : way.seconds_per_row + 0.3 * (per_row - way.seconds_per_row);
  }
  double seconds_per_row(bool chunks) const { return chunks ? chunks_.seconds_per_row : even_.seconds_per_row; }

 private:
  struct WayTime {  // one way's wall seconds per row, averaged over its batches
    double seconds_per_row = 0;
    long batches = 0;
  };
  WayTime even_, chunks_;
  bool in_chunks_ = false;  // the way in use
  long batches_ = 0;        // batches decided by comparing the two ways
};

}  // namespace cicada::runtime
