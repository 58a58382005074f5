#include "output_worker.hpp"

#include <chrono>

namespace sph::app {

OutputWorker::OutputWorker(std::size_t capacity, bool threaded)
    : capacity_(capacity == 0 ? 1 : capacity), threaded_(threaded) {
    if (threaded_)
        thread_ = std::thread([this] { loop(); });
}

OutputWorker::~OutputWorker() {
    if (!threaded_)
        return;
    {
        std::unique_lock lock(m_);
        changed_.wait(lock, [&] { return (jobs_.empty() && !busy_) || failure_; });
        quit_ = true;
    }
    changed_.notify_all();
    thread_.join();
}

void OutputWorker::rethrowLocked() {
    if (failure_)
        std::rethrow_exception(failure_);
}

void OutputWorker::post(std::function<void()> job) {
    if (!threaded_) {
        if (failure_)
            std::rethrow_exception(failure_);
        try {
            job();
        } catch (...) {
            failure_ = std::current_exception();
            throw;
        }
        return;
    }
    std::unique_lock lock(m_);
    rethrowLocked();
    if (jobs_.size() >= capacity_) {
        const auto t0 = std::chrono::steady_clock::now();
        changed_.wait(lock, [&] { return jobs_.size() < capacity_ || failure_; });
        waited_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        rethrowLocked();
    }
    jobs_.push_back(std::move(job));
    changed_.notify_all();
}

void OutputWorker::drain() {
    if (!threaded_) {
        if (failure_)
            std::rethrow_exception(failure_);
        return;
    }
    std::unique_lock lock(m_);
    const auto t0 = std::chrono::steady_clock::now();
    changed_.wait(lock, [&] { return (jobs_.empty() && !busy_) || failure_; });
    waited_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rethrowLocked();
}

bool OutputWorker::idle() {
    if (!threaded_)
        return true;
    std::lock_guard lock(m_);
    return jobs_.empty() && !busy_;
}

void OutputWorker::loop() {
    std::unique_lock lock(m_);
    for (;;) {
        changed_.wait(lock, [&] { return !jobs_.empty() || quit_; });
        if (jobs_.empty() && quit_)
            return;
        std::function<void()> job = std::move(jobs_.front());
        jobs_.pop_front();
        busy_ = true;
        lock.unlock();
        std::exception_ptr err;
        try {
            job();
        } catch (...) {
            err = std::current_exception();
        }
        lock.lock();
        busy_ = false;
        if (err && !failure_) {
            failure_ = err;
            jobs_.clear(); // nothing after a failed job runs
        }
        changed_.notify_all();
    }
}

} // namespace sph::app
