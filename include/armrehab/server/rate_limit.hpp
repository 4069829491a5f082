#pragma once
// Token bucket for one connection's commands: up to `burst` commands at once, refilled at `rate`
// per second. The caller passes the time, so that tests need no clock. Not thread-safe (one per
// connection, used from its strand).

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace armrehab::server {

struct RateLimit {
  double burst = 20;  // bucket size [commands], >= 1
  double rate = 10;   // refill [commands/s], > 0
};

class TokenBucket {
 public:
  using Clock = std::chrono::steady_clock;

  // Starts full. Throws std::invalid_argument unless burst >= 1 and rate > 0 (finite).
  explicit TokenBucket(const RateLimit& limit, Clock::time_point now = Clock::now())
      : limit_(limit), tokens_(limit.burst), last_(now) {
    if (!(limit.burst >= 1 && limit.burst <= 1e6) || !(limit.rate > 0 && limit.rate <= 1e6)) {
      throw std::invalid_argument("rate limit: burst must be in [1, 1e6] and rate in (0, 1e6] per s");
    }
  }

  // Takes one token if there is one: tokens = min(burst, tokens + rate dt), then tokens -= 1.
  bool try_take(Clock::time_point now) {
    refill(now);
    if (tokens_ < 1) return false;
    tokens_ -= 1;
    return true;
  }

  double tokens(Clock::time_point now) {
    refill(now);
    return tokens_;
  }

 private:
  void refill(Clock::time_point now) {
    if (now > last_) {
      const double dt = std::chrono::duration<double>(now - last_).count();
      tokens_ = std::min(limit_.burst, tokens_ + limit_.rate * dt);
      last_ = now;
    }
  }

  RateLimit limit_;
  double tokens_;
  Clock::time_point last_;
};

}  // namespace armrehab::server
