//! Node time: the sim time from `/clock` (`rosgraph_msgs/msg/Clock`) when the parameter
//! `use_sim_time` is true, the wall clock otherwise.
//!
//! ros2-client's own `/clock` handling subscribes with the wrong type
//! (`builtin_interfaces/Time`), so the runtime subscribes `/clock` itself and keeps the
//! latest sim time here. Before the first `/clock` message, sim time is zero (as in rclcpp).

use eslas_msgs::builtin_interfaces::Time;
use tokio::sync::watch;

/// A cheap, cloneable handle to a node's time source.
#[derive(Debug, Clone)]
pub struct Clock {
    use_sim_time: bool,
    sim: watch::Receiver<Option<Time>>,
}

/// The writing side of a sim [`Clock`] (held by the `/clock` subscription task).
#[derive(Debug)]
pub struct SimTimeSetter {
    tx: watch::Sender<Option<Time>>,
}

impl SimTimeSetter {
    /// Sets the current sim time.
    pub fn set(&self, t: Time) {
        self.tx.send_replace(Some(t));
    }
}

impl Clock {
    /// A wall clock.
    pub fn wall() -> Clock {
        let (_tx, sim) = watch::channel(None);
        Clock {
            use_sim_time: false,
            sim,
        }
    }

    /// A sim clock and its setter.
    pub fn sim() -> (Clock, SimTimeSetter) {
        let (tx, sim) = watch::channel(None);
        (
            Clock {
                use_sim_time: true,
                sim,
            },
            SimTimeSetter { tx },
        )
    }

    /// Does this clock follow `/clock`?
    pub fn use_sim_time(&self) -> bool {
        self.use_sim_time
    }

    /// The current time: the latest sim time (zero before the first `/clock` message), or
    /// the wall time since the Unix epoch.
    pub fn now(&self) -> Time {
        if self.use_sim_time {
            self.sim.borrow().unwrap_or_default()
        } else {
            wall_now()
        }
    }

    /// The latest sim time received, if any (always `None` for a wall clock).
    pub fn sim_time(&self) -> Option<Time> {
        *self.sim.borrow()
    }

    /// Waits until a `/clock` message has been received (returns at once for a wall clock).
    pub async fn wait_for_sim_time(&self) -> Time {
        if !self.use_sim_time {
            return wall_now();
        }
        let mut rx = self.sim.clone();
        let got = rx
            .wait_for(Option::is_some)
            .await
            .ok()
            .map(|t| t.unwrap_or_default());
        match got {
            Some(t) => t,
            None => std::future::pending().await,
        }
    }

    /// Waits for the next change of the sim time and returns it (pending forever on a wall
    /// clock, or when the `/clock` subscription has ended).
    pub async fn changed(&self) -> Time {
        let mut rx = self.sim.clone();
        rx.mark_unchanged();
        if !self.use_sim_time || rx.changed().await.is_err() {
            return std::future::pending().await;
        }
        let t = *rx.borrow();
        t.unwrap_or_default()
    }
}

/// The wall time since the Unix epoch.
pub fn wall_now() -> Time {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos().min(u64::MAX as u128) as u64)
        .unwrap_or(0);
    Time::from_nanos(nanos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sim_and_wall() {
        let (c, set) = Clock::sim();
        assert_eq!(c.now(), Time::default());
        assert_eq!(c.sim_time(), None);
        set.set(Time {
            sec: 5,
            nanosec: 10,
        });
        assert_eq!(
            c.clone().now(),
            Time {
                sec: 5,
                nanosec: 10
            }
        );
        let w = Clock::wall();
        assert!(w.now().sec > 1_600_000_000);
        assert!(!w.use_sim_time());
    }

    #[tokio::test]
    async fn waits() {
        let (c, set) = Clock::sim();
        let c2 = c.clone();
        let h = tokio::spawn(async move { c2.wait_for_sim_time().await });
        set.set(Time { sec: 1, nanosec: 0 });
        assert_eq!(h.await.unwrap(), Time { sec: 1, nanosec: 0 });
        let c3 = c.clone();
        let h = tokio::spawn(async move { c3.changed().await });
        tokio::task::yield_now().await;
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
        set.set(Time { sec: 2, nanosec: 0 });
        assert_eq!(h.await.unwrap(), Time { sec: 2, nanosec: 0 });
    }
}
