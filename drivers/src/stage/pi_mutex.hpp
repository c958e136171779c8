// A mutex with priority inheritance (PTHREAD_PRIO_INHERIT): the stage's state lock is
// taken by the real-time haptic thread (fault, stream stats, stream target) and by the
// stream thread at ordinary priority. With a plain mutex, a stream thread preempted while
// holding it would stall the haptic loop for as long as the scheduler keeps it off the CPU;
// with inheritance it runs at the waiter's priority until it lets go.
#pragma once

#include <pthread.h>

#include <system_error>

namespace otf::drivers {

class PiMutex {
public:
    PiMutex() {
        pthread_mutexattr_t attributes;
        pthread_mutexattr_init(&attributes);
        pthread_mutexattr_setprotocol(&attributes, PTHREAD_PRIO_INHERIT);
        const int status = pthread_mutex_init(&mutex_, &attributes);
        pthread_mutexattr_destroy(&attributes);
        if (status != 0) throw std::system_error(status, std::generic_category(), "pthread_mutex_init");
    }
    ~PiMutex() { pthread_mutex_destroy(&mutex_); }
    PiMutex(const PiMutex&) = delete;
    PiMutex& operator=(const PiMutex&) = delete;

    // Lockable, for std::lock_guard, std::unique_lock and std::condition_variable_any.
    void lock() {
        const int status = pthread_mutex_lock(&mutex_);
        if (status != 0) throw std::system_error(status, std::generic_category(), "pthread_mutex_lock");
    }
    bool try_lock() { return pthread_mutex_trylock(&mutex_) == 0; }
    void unlock() { pthread_mutex_unlock(&mutex_); }

private:
    pthread_mutex_t mutex_;
};

}  // namespace otf::drivers
