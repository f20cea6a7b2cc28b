//! A minimal executor for ethercrab's futures on the thread that awaits them: poll, park
//! until the PDU loop (or ethercrab's timer) wakes the thread, poll again. The runtime has
//! no async runtime; the cycle awaits one exchange per cycle this way. The waker is made
//! once, so a `block_on` in the cycle allocates nothing.

use std::future::Future;
use std::sync::Arc;
use std::task::{Context, Poll, Wake, Waker};
use std::thread::Thread;
use std::time::{Duration, Instant};

/// Unparks the thread that made it.
struct Unpark(Thread);

impl Wake for Unpark {
    fn wake(self: Arc<Self>) {
        self.0.unpark();
    }

    fn wake_by_ref(self: &Arc<Self>) {
        self.0.unpark();
    }
}

/// Longest park between two polls: a wake-up normally comes at once (the answer's
/// arrival); the bound only keeps a future polled on another thread than the waker's
/// progressing instead of hanging.
const LONGEST_PARK: Duration = Duration::from_millis(1);

/// Runs futures to completion on the thread that made it.
#[derive(Clone, Debug)]
pub struct Executor {
    waker: Waker,
}

impl Executor {
    /// An executor for the calling thread.
    pub fn for_this_thread() -> Executor {
        Executor {
            waker: Arc::new(Unpark(std::thread::current())).into(),
        }
    }

    /// Polls `future` until it is ready, parking between polls.
    pub fn block_on<F: Future>(&self, future: F) -> F::Output {
        let mut future = std::pin::pin!(future);
        let mut context = Context::from_waker(&self.waker);
        loop {
            if let Poll::Ready(output) = future.as_mut().poll(&mut context) {
                return output;
            }
            std::thread::park_timeout(LONGEST_PARK);
        }
    }

    /// [`Executor::block_on`] until `deadline`; `None` when the future was not ready by
    /// then (it is dropped: ethercrab releases a frame still in flight).
    pub fn block_on_until<F: Future>(&self, future: F, deadline: Instant) -> Option<F::Output> {
        let mut future = std::pin::pin!(future);
        let mut context = Context::from_waker(&self.waker);
        loop {
            if let Poll::Ready(output) = future.as_mut().poll(&mut context) {
                return Some(output);
            }
            let now = Instant::now();
            if now >= deadline {
                return None;
            }
            std::thread::park_timeout(LONGEST_PARK.min(deadline - now));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A future woken from another thread completes on this one.
    #[test]
    fn a_future_woken_from_another_thread_completes() {
        let (sender, receiver) = std::sync::mpsc::channel::<Waker>();
        let done = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let flag = done.clone();
        let helper = std::thread::spawn(move || {
            let waker = receiver.recv().unwrap();
            flag.store(true, std::sync::atomic::Ordering::Release);
            waker.wake();
        });
        let mut sent = false;
        let value = Executor::for_this_thread().block_on(std::future::poll_fn(|cx| {
            if done.load(std::sync::atomic::Ordering::Acquire) {
                return Poll::Ready(42);
            }
            if !sent {
                sender.send(cx.waker().clone()).unwrap();
                sent = true;
            }
            Poll::Pending
        }));
        helper.join().unwrap();
        assert_eq!(value, 42);
    }

    /// A future that never completes is given up at its deadline.
    #[test]
    fn a_future_never_ready_is_given_up_at_the_deadline() {
        let deadline = Instant::now() + Duration::from_millis(20);
        let never = std::future::pending::<()>();
        assert_eq!(
            Executor::for_this_thread().block_on_until(never, deadline),
            None
        );
        assert!(Instant::now() >= deadline);
    }
}
