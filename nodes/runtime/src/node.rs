//! The ROS 2 node: DDS participant from the ROS 2 environment, node name and namespace
//! from the command line, parameters declared to the ROS 2 parameter services, name
//! resolution, QoS, publishers and subscriptions, services, time, logging and shutdown.

use crate::args::RosArgs;
use crate::drops::{DropLog, DropReason};
use crate::log::{init_tracing, LogLevel, Logger};
use crate::names::{NameError, NameResolver};
use crate::param_server::{ParamChange, ParamRegistry, ParamServices, ParamSpec};
use crate::params::{ParamError, ParamRule, ParamValue, Parameters};
use crate::qos::Qos;
use crate::strict::Strict;
use crate::time::{Clock, SimTimeSetter};
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::rosgraph_msgs::Clock as ClockMsg;
use eslas_msgs::RosMessage;
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, ServiceMapping, ServiceTypeName};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::net::Ipv4Addr;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use thiserror::Error;
use tokio::task::JoinHandle;

/// A node error.
#[derive(Debug, Error)]
pub enum NodeError {
    /// A ROS 2 environment variable is malformed.
    #[error("environment variable {var}='{value}': {reason}")]
    Env {
        /// Variable.
        var: &'static str,
        /// Its value.
        value: String,
        /// What is wrong.
        reason: String,
    },
    /// A name does not resolve.
    #[error(transparent)]
    Name(#[from] NameError),
    /// A parameter is wrong.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The DDS layer failed.
    #[error("DDS: {0}")]
    Dds(String),
    /// Not called inside a tokio runtime.
    #[error("eslas_runtime::Node must be created inside a tokio runtime")]
    NoRuntime,
    /// A service call got no answer in time.
    #[error("service '{service}': no response within {timeout_s} s")]
    Timeout {
        /// Service.
        service: String,
        /// Timeout, seconds.
        timeout_s: f64,
    },
}

fn dds<E: std::fmt::Display>(what: &str) -> impl FnOnce(E) -> NodeError + '_ {
    move |e| NodeError::Dds(format!("{what}: {e}"))
}

/// How far DDS discovery reaches (`ROS_AUTOMATIC_DISCOVERY_RANGE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscoveryRange {
    /// `LOCALHOST` (or legacy `ROS_LOCALHOST_ONLY=1`, which wins over `SUBNET` as in rcl):
    /// only the loopback interface is used for multicast and advertised
    /// (`with_only_networks([127.0.0.1])`).
    Localhost,
    /// `SUBNET` (default): every interface.
    Subnet,
    /// `OFF`: RustDDS cannot switch discovery off, so this behaves like `Localhost` (a
    /// warning says so): never beyond this machine.
    Off,
}

/// The ROS 2 DDS environment: `ROS_DOMAIN_ID`, `ROS_AUTOMATIC_DISCOVERY_RANGE`,
/// `ROS_LOCALHOST_ONLY`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DdsEnv {
    /// Domain id, 0..=232.
    pub domain_id: u16,
    /// Discovery range.
    pub range: DiscoveryRange,
}

impl DdsEnv {
    /// Reads the process environment.
    pub fn from_env() -> Result<DdsEnv, NodeError> {
        Self::from_vars(|k| std::env::var(k).ok())
    }

    /// Reads the variables through `get` (for tests).
    pub fn from_vars(get: impl Fn(&str) -> Option<String>) -> Result<DdsEnv, NodeError> {
        let domain_id = match get("ROS_DOMAIN_ID").map(|s| s.trim().to_string()) {
            None => 0,
            Some(s) if s.is_empty() => 0,
            Some(s) => match s.parse::<u16>() {
                Ok(d) if d <= 232 => d,
                _ => {
                    return Err(NodeError::Env {
                        var: "ROS_DOMAIN_ID",
                        value: s,
                        reason: "must be an integer in 0..=232".into(),
                    })
                }
            },
        };
        let range =
            match get("ROS_AUTOMATIC_DISCOVERY_RANGE").map(|s| s.trim().to_ascii_uppercase()) {
                Some(s) if s == "LOCALHOST" => DiscoveryRange::Localhost,
                Some(s) if s == "SUBNET" => DiscoveryRange::Subnet,
                Some(s) if s == "OFF" => DiscoveryRange::Off,
                Some(s) if !s.is_empty() && s != "SYSTEM_DEFAULT" => {
                    return Err(NodeError::Env {
                        var: "ROS_AUTOMATIC_DISCOVERY_RANGE",
                        value: s,
                        reason: "must be LOCALHOST, SUBNET, OFF or SYSTEM_DEFAULT".into(),
                    })
                }
                _ => DiscoveryRange::Subnet,
            };
        // rcl: the deprecated ROS_LOCALHOST_ONLY=1 is still honoured and wins
        let legacy_localhost = get("ROS_LOCALHOST_ONLY").is_some_and(|s| s.trim() == "1");
        let range = if legacy_localhost && range != DiscoveryRange::Off {
            DiscoveryRange::Localhost
        } else {
            range
        };
        Ok(DdsEnv { domain_id, range })
    }

    /// Builds the DDS participant.
    pub fn participant(&self) -> Result<rustdds::DomainParticipant, NodeError> {
        let mut b = rustdds::DomainParticipantBuilder::new(self.domain_id);
        if self.range != DiscoveryRange::Subnet {
            b = b.with_only_networks([Ipv4Addr::LOCALHOST]);
        }
        b.build().map_err(dds("creating the DDS participant"))
    }
}

/// Descriptions of the parameters every node may read through the runtime.
const RUNTIME_PARAMS: &[(&str, &str)] = &[
    ("lockstep", "Lockstep tick protocol (docs/interfaces.md): answer each tick exactly once when its inputs are joined, instead of free-running on the latest inputs (bool)"),
];

/// CDR wrapper that makes any serde type a `ros2_client::Message` (for services).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(transparent)]
struct Wire<T>(T);
impl<T: Serialize + DeserializeOwned> ros2_client::Message for Wire<T> {}

/// A typed publisher (see [`Node::publisher`]).
pub struct Publisher<T: Serialize> {
    inner: ros2_client::Publisher<T>,
    topic: String,
}

impl<T: Serialize> Publisher<T> {
    /// Publishes `msg` (a reliable writer may wait up to 100 ms for buffer space).
    pub fn publish(&self, msg: T) -> Result<(), NodeError> {
        self.inner
            .publish(msg)
            .map_err(|e| NodeError::Dds(format!("publishing on {}: {e}", self.topic)))
    }

    /// Publishes `msg`, awaiting buffer space instead of blocking the thread.
    pub async fn publish_async(&self, msg: T) -> Result<(), NodeError> {
        self.inner
            .async_publish(msg)
            .await
            .map_err(|e| NodeError::Dds(format!("publishing on {}: {e}", self.topic)))
    }

    /// The fully qualified topic name.
    pub fn topic(&self) -> &str {
        &self.topic
    }
}

/// The DDS writer a sample came from (its publisher GID), for pinning a lockstep topic to
/// one writer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct WriterId(pub [u8; 16]);

impl WriterId {
    /// The GUID prefix: the DDS participant (the node) the writer belongs to.
    pub fn participant(&self) -> [u8; 12] {
        let mut p = [0u8; 12];
        p.copy_from_slice(&self.0[..12]);
        p
    }
}

impl std::fmt::Display for WriterId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for b in &self.0 {
            write!(f, "{b:02x}")?;
        }
        Ok(())
    }
}

/// The drop counts a node and its subscriptions share ([`Node::drop_message`]); a clone
/// counts into the same log from another task ([`Node::drop_counter`]).
#[derive(Clone)]
pub struct Drops {
    log: Arc<Mutex<DropLog>>,
    logger: Logger,
}

impl Drops {
    /// Counts one drop and logs it rate-limited (the first, then every power of two).
    pub fn record(&self, topic: &str, reason: DropReason, detail: &str) {
        let line = match self.log.lock() {
            Ok(mut g) => g.record(topic, reason, detail),
            Err(poisoned) => poisoned.into_inner().record(topic, reason, detail),
        };
        if let Some(line) = line {
            self.logger.warn(&line);
        }
    }

    fn snapshot(&self) -> DropLog {
        match self.log.lock() {
            Ok(g) => g.clone(),
            Err(poisoned) => poisoned.into_inner().clone(),
        }
    }
}

/// A typed subscription (see [`Node::subscription`]).
pub struct Subscription<T> {
    inner: ros2_client::Subscription<Strict<T>>,
    topic: String,
    drops: Drops,
}

impl<T: RosMessage + DeserializeOwned + 'static> Subscription<T> {
    /// The next message. Samples that do not decode strictly ([`crate::strict`]) or fail
    /// [`RosMessage::validate`] are dropped and counted ([`Node::drops`]), so this only
    /// returns good messages. Cancel-safe (usable in `tokio::select!`).
    pub async fn recv(&self) -> T {
        self.recv_from().await.0
    }

    /// [`Subscription::recv`] with the writer the message came from.
    pub async fn recv_from(&self) -> (T, WriterId) {
        loop {
            let got = self.inner.async_take().await;
            if let Some(m) = self.check(got) {
                return m;
            }
            tokio::task::yield_now().await;
        }
    }

    fn check(
        &self,
        got: Result<(Strict<T>, ros2_client::MessageInfo), impl std::fmt::Display>,
    ) -> Option<(T, WriterId)> {
        match got {
            Ok((Strict(msg), info)) => match msg.validate() {
                Ok(()) => Some((msg, WriterId(info.publisher_gid().to_bytes16()))),
                Err(e) => {
                    self.drops
                        .record(&self.topic, DropReason::Invalid, &e.to_string());
                    None
                }
            },
            Err(e) => {
                self.drops
                    .record(&self.topic, DropReason::Undecodable, &e.to_string());
                None
            }
        }
    }

    /// A message if one is waiting (bad samples are dropped and counted as by
    /// [`Subscription::recv`]).
    pub fn try_recv(&self) -> Option<T> {
        loop {
            match self.inner.take() {
                Ok(Some(got)) => {
                    if let Some((m, _)) = self.check(Ok::<_, String>(got)) {
                        return Some(m);
                    }
                }
                Ok(None) => return None,
                Err(e) => {
                    self.drops
                        .record(&self.topic, DropReason::Undecodable, &e.to_string());
                }
            }
        }
    }

    /// The fully qualified topic name.
    pub fn topic(&self) -> &str {
        &self.topic
    }
}

/// The id of a service request, to answer it with [`ServiceServer::respond`].
#[derive(Debug, Clone, Copy)]
pub struct RequestId(ros2_client::RmwRequestId);

/// A service server (see [`Node::service_server`]).
pub struct ServiceServer<Req, Resp>
where
    Req: Serialize + DeserializeOwned + Clone + 'static,
    Resp: Serialize + DeserializeOwned + 'static,
{
    inner: ros2_client::Server<Wire<Req>, Wire<Resp>>,
    service: String,
}

impl<Req, Resp> ServiceServer<Req, Resp>
where
    Req: Serialize + DeserializeOwned + Clone + 'static,
    Resp: Serialize + DeserializeOwned + 'static,
{
    /// The next request (bad samples are logged and skipped). Cancel-safe.
    pub async fn recv(&self) -> (RequestId, Req) {
        loop {
            match self.inner.async_receive_request().await {
                Ok((id, Wire(req))) => return (RequestId(id), req),
                Err(e) => {
                    tracing::warn!(target: "eslas", "dropping a bad request on {}: {e}", self.service);
                    tokio::task::yield_now().await;
                }
            }
        }
    }

    /// Answers request `id`.
    pub async fn respond(&self, id: RequestId, resp: Resp) -> Result<(), NodeError> {
        self.inner
            .async_send_response(id.0, Wire(resp))
            .await
            .map_err(|e| NodeError::Dds(format!("responding on {}: {e:?}", self.service)))
    }

    /// The fully qualified service name.
    pub fn service(&self) -> &str {
        &self.service
    }
}

/// A service client (see [`Node::service_client`]).
pub struct ServiceClient<Req, Resp>
where
    Req: Serialize + DeserializeOwned + Clone + 'static,
    Resp: Serialize + DeserializeOwned + 'static,
{
    inner: ros2_client::Client<Wire<Req>, Wire<Resp>>,
    service: String,
}

impl<Req, Resp> ServiceClient<Req, Resp>
where
    Req: Serialize + DeserializeOwned + Clone + 'static,
    Resp: Serialize + DeserializeOwned + 'static,
{
    /// Calls the service, waiting at most `timeout` for the response. The server must have
    /// been discovered (requests are volatile): retry on [`NodeError::Timeout`].
    pub async fn call(&self, req: Req, timeout: Duration) -> Result<Resp, NodeError> {
        let fut = self.inner.async_call_service(Wire(req));
        match tokio::time::timeout(timeout, fut).await {
            Ok(Ok(Wire(resp))) => Ok(resp),
            Ok(Err(e)) => Err(NodeError::Dds(format!("calling {}: {e:?}", self.service))),
            Err(_) => Err(NodeError::Timeout {
                service: self.service.clone(),
                timeout_s: timeout.as_secs_f64(),
            }),
        }
    }

    /// The fully qualified service name.
    pub fn service(&self) -> &str {
        &self.service
    }
}

/// A ROS 2 node on ros2-client / RustDDS.
///
/// ```no_run
/// use eslas_runtime::{ros_info, shutdown_signal, Node, Qos, RosArgs};
/// use eslas_msgs::{Motivation, Perception};
///
/// #[tokio::main(flavor = "current_thread")]
/// async fn main() -> Result<(), Box<dyn std::error::Error>> {
///     let args = RosArgs::from_env()?;
///     let node = Node::new("eslas_motivation", &args)?;
///     let gain = node.params().get_f64("gain", 1.0)?;
///     let sub = node.subscription::<Perception>("perception", Qos::Lockstep)?;
///     let publ = node.publisher::<Motivation>("motivation", Qos::Lockstep)?;
///     let mut stop = std::pin::pin!(shutdown_signal());
///     loop {
///         tokio::select! {
///             _ = &mut stop => break,
///             p = sub.recv() => {
///                 let m = Motivation { stamp: p.stamp, tick: p.tick, wellbeing: gain, ..Default::default() };
///                 if let Err(e) = publ.publish(m) { ros_info!(node, "{e}"); }
///             }
///         }
///     }
///     node.shutdown().await;
///     Ok(())
/// }
/// ```
pub struct Node {
    /// The parameter services (`crate::param_server`).
    param_services: Option<Arc<ParamServices>>,
    param_task: Option<JoinHandle<()>>,
    /// Accepted sets of settable parameters, for the node's loop ([`Node::param_changes`]).
    param_changes: Mutex<Option<tokio::sync::mpsc::UnboundedReceiver<ParamChange>>>,
    /// `None` once shut down.
    ros: Mutex<Option<ros2_client::Node>>,
    resolver: NameResolver,
    params: Parameters,
    /// The `--params-file`s the node was started with, for [`Node::file_params_of`].
    param_files: Vec<ParamRule>,
    clock: Clock,
    logger: Logger,
    env: DdsEnv,
    spinner: Option<JoinHandle<()>>,
    clock_task: Option<JoinHandle<()>>,
    drops: Drops,
    /// `drops_file`: where the drop counts are written at shutdown (JSON).
    drops_file: Option<std::path::PathBuf>,
}

impl Node {
    /// Creates the node `default_name` (renamed by `-r __node:=`, placed by `-r __ns:=`) with
    /// the DDS settings of the environment. Must run inside a tokio runtime (the spinner
    /// and the `/clock` subscription run as tasks).
    pub fn new(default_name: &str, args: &RosArgs) -> Result<Node, NodeError> {
        Self::with_env(default_name, args, DdsEnv::from_env()?)
    }

    /// Like [`Node::new`] with explicit DDS settings.
    pub fn with_env(default_name: &str, args: &RosArgs, env: DdsEnv) -> Result<Node, NodeError> {
        let rt = tokio::runtime::Handle::try_current().map_err(|_| NodeError::NoRuntime)?;
        let name = args.node_name(default_name);
        let resolver = NameResolver::new(
            &args.namespace(default_name),
            &name,
            default_name,
            &args.remaps,
        )?;
        let fqn = resolver.node_fqn();
        let logger_name = fqn.trim_start_matches('/').replace('/', ".");
        let level = args.log_level_for_logger(&logger_name, &name);
        init_tracing(level);
        let params = Parameters::resolve(&args.param_rules, &fqn, default_name);
        let use_sim_time = params.get_bool("use_sim_time", false)?;
        let drops_file = params.get_string("drops_file", "")?;

        let participant = env.participant()?;
        let context = ros2_client::Context::from_domain_participant(participant)
            .map_err(dds("creating the ROS 2 context"))?;

        // ros2-client's parameter services and store stay off: the runtime serves the
        // parameters itself (`crate::param_server`: effective values, descriptions,
        // read_only, sets answered with a reason), and without `use_sim_time` in
        // ros2-client's store its spinner reads no /clock (vendor/ros2-client/ESLAS-PATCH.md):
        // the runtime's own rosgraph_msgs/Clock reader below is the node's one /clock reader.
        let options = NodeOptions::new()
            .enable_rosout(args.rosout.unwrap_or(true))
            .start_parameter_services(false);
        let node_name = NodeName::new(resolver.namespace(), &name).map_err(dds("node name"))?;
        let mut ros = context
            .new_node(node_name, options)
            .map_err(dds("creating the node"))?;

        let spinner = ros.spinner().map_err(dds("creating the spinner"))?;
        let spinner = rt.spawn(async move {
            if let Err(e) = spinner.spin().await {
                tracing::error!(target: "eslas", "ROS 2 spinner stopped: {e}");
            }
        });

        let logger_name = fqn.trim_start_matches('/').replace('/', ".");
        let rosout = if args.rosout.unwrap_or(true) {
            Some(ros.logging_handle())
        } else {
            None
        };
        let (clock, clock_setter) = if use_sim_time {
            let (clock, setter) = Clock::sim();
            (clock, Some(setter))
        } else {
            (Clock::wall(), None)
        };
        let logger = Logger::new(&logger_name, level, rosout, clock.clone());
        let drops = Drops {
            log: Arc::new(Mutex::new(DropLog::default())),
            logger: logger.clone(),
        };
        let clock_task = if let Some(setter) = clock_setter {
            let topic = ros
                .create_topic(
                    &Name::new("/", "clock").map_err(dds("clock topic"))?,
                    MessageTypeName::new(ClockMsg::PACKAGE, ClockMsg::NAME),
                    &Qos::Clock.profile(),
                )
                .map_err(dds("creating /clock"))?;
            let sub = ros
                .create_subscription::<Strict<ClockMsg>>(&topic, Some(Qos::Clock.profile()))
                .map_err(dds("subscribing /clock"))?;
            let sub = Subscription {
                inner: sub,
                topic: "/clock".into(),
                drops: drops.clone(),
            };
            Some(rt.spawn(follow_clock(sub, setter)))
        } else {
            None
        };
        for miss in crate::params::namespace_misses(&args.param_rules, &fqn) {
            logger.warn(&miss);
        }
        if env.range == DiscoveryRange::Off {
            logger.warn("ROS_AUTOMATIC_DISCOVERY_RANGE=OFF is not supported by RustDDS: discovery stays on this host (LOCALHOST)");
        }
        let ros = Mutex::new(Some(ros));
        let (param_tx, param_rx) = tokio::sync::mpsc::unbounded_channel();
        let mut node = Node {
            ros,
            resolver,
            params,
            param_files: args
                .param_rules
                .iter()
                .filter(|r| matches!(r, ParamRule::File(_)))
                .cloned()
                .collect(),
            clock,
            logger,
            env,
            spinner: Some(spinner),
            clock_task,
            param_services: None,
            param_task: None,
            param_changes: Mutex::new(Some(param_rx)),
            drops,
            drops_file: (!drops_file.is_empty()).then(|| drops_file.into()),
        };
        node.start_parameter_services(param_tx, use_sim_time, level)?;
        Ok(node)
    }

    /// Creates the parameter services and `/parameter_events`, declares the runtime's own
    /// parameters (`use_sim_time`, `log_level`) and starts serving.
    fn start_parameter_services(
        &mut self,
        changes: tokio::sync::mpsc::UnboundedSender<ParamChange>,
        use_sim_time: bool,
        level: LogLevel,
    ) -> Result<(), NodeError> {
        use ros2_client::rcl_interfaces as srv;
        let rt = tokio::runtime::Handle::try_current().map_err(|_| NodeError::NoRuntime)?;
        let events = self.publisher::<crate::param_server::ParameterEvent>(
            "/parameter_events",
            Qos::ParameterEvents,
        )?;
        let fqn = self.fqn();
        let services = Arc::new(ParamServices::new(
            Arc::new(ParamRegistry::default()),
            events,
            fqn.clone(),
            self.clock.clone(),
        ));
        let base = fqn.trim_end_matches('/');
        let list = self.service_server::<srv::ListParametersRequest, srv::ListParametersResponse>(
            &format!("{base}/list_parameters"),
            "rcl_interfaces",
            "ListParameters",
        )?;
        let get = self.service_server::<srv::GetParametersRequest, srv::GetParametersResponse>(
            &format!("{base}/get_parameters"),
            "rcl_interfaces",
            "GetParameters",
        )?;
        let types = self
            .service_server::<srv::GetParameterTypesRequest, srv::GetParameterTypesResponse>(
                &format!("{base}/get_parameter_types"),
                "rcl_interfaces",
                "GetParameterTypes",
            )?;
        let describe = self
            .service_server::<srv::DescribeParametersRequest, srv::DescribeParametersResponse>(
                &format!("{base}/describe_parameters"),
                "rcl_interfaces",
                "DescribeParameters",
            )?;
        let set = self.service_server::<srv::SetParametersRequest, srv::SetParametersResponse>(
            &format!("{base}/set_parameters"),
            "rcl_interfaces",
            "SetParameters",
        )?;
        // SetParametersAtomically's request has SetParameters' layout (one Parameter[]).
        let set_atomic = self
            .service_server::<srv::SetParametersRequest, srv::SetParametersAtomicallyResponse>(
                &format!("{base}/set_parameters_atomically"),
                "rcl_interfaces",
                "SetParametersAtomically",
            )?;
        let logger = self.logger.clone();
        let level_check = |v: &ParamValue| match v {
            ParamValue::String(s) if LogLevel::parse(s).is_some() => Ok(()),
            _ => Err("must be one of: debug, info, warn, error, fatal".to_string()),
        };
        let level_name = match level {
            LogLevel::Debug => "debug",
            LogLevel::Info => "info",
            LogLevel::Warn => "warn",
            LogLevel::Error => "error",
            LogLevel::Fatal => "fatal",
        };
        let builtin = services.registry.declare(vec![
            ParamSpec::read_only(
                "use_sim_time",
                ParamValue::Bool(use_sim_time),
                "Stamp with and wait on sim time from /clock (rosgraph_msgs/msg/Clock) instead of the wall clock; read at start-up (bool)",
            ),
            ParamSpec::settable(
                "log_level",
                ParamValue::String(level_name.to_string()),
                "Lowest severity this node logs to stderr and /rosout, settable at run time (string; the start value comes from --log-level)",
            )
            .with_check("one of: debug, info, warn, error, fatal", level_check),
        ]);
        services.publish(&builtin);
        let s = Arc::clone(&services);
        let task = rt.spawn(async move {
            let sink = |c: ParamChange| {
                if c.name == "log_level" {
                    if let ParamValue::String(l) = &c.value {
                        if let Some(l) = LogLevel::parse(l) {
                            logger.set_level(l);
                        }
                    }
                } else {
                    let _ = changes.send(c);
                }
            };
            loop {
                let sent = tokio::select! {
                    (id, r) = list.recv() => list.respond(id, srv::ListParametersResponse { result: s.registry.list(&r.prefixes, r.depth) }).await,
                    (id, r) = get.recv() => get.respond(id, srv::GetParametersResponse { values: s.get(&r.names) }).await,
                    (id, r) = types.recv() => types.respond(id, srv::GetParameterTypesResponse { values: s.types(&r.names) }).await,
                    (id, r) = describe.recv() => describe.respond(id, srv::DescribeParametersResponse { values: s.describe(&r.names) }).await,
                    (id, r) = set.recv() => {
                        let results = s.set(&r.parameter, false, &sink);
                        set.respond(id, srv::SetParametersResponse { results }).await
                    }
                    (id, r) = set_atomic.recv() => {
                        let result = s.set(&r.parameter, true, &sink).into_iter().find(|r| !r.successful)
                            .unwrap_or(ros2_client::parameters::raw::SetParametersResult { successful: true, reason: String::new() });
                        set_atomic.respond(id, srv::SetParametersAtomicallyResponse { result }).await
                    }
                };
                if let Err(e) = sent {
                    tracing::warn!(target: "eslas", "parameter service: {e}");
                }
            }
        });
        self.param_services = Some(services);
        self.param_task = Some(task);
        Ok(())
    }

    /// Declares parameters to the ROS 2 parameter services (`ros2 param list/get/describe`)
    /// and publishes them on `/parameter_events`; a name declared before is re-declared.
    pub fn declare_parameters(&self, specs: Vec<ParamSpec>) {
        if let Some(s) = &self.param_services {
            let changes = s.registry.declare(specs);
            s.publish(&changes);
        }
    }

    /// Declares every parameter the node has read so far ([`Parameters::effective`]: the
    /// value in use, defaults included; read through a typed getter or
    /// [`crate::config::load_effective`]) as read-only, with the description `docs` has for
    /// its last name segment ([`crate::param_server::field_docs`]), unless already declared.
    /// Then `settable` (parameters that take effect at run time: [`Node::param_changes`]).
    /// Parameters that were set but not read are not declared: see
    /// [`Node::warn_unused_params`].
    pub fn declare_read_parameters(
        &self,
        docs: &std::collections::BTreeMap<String, String>,
        settable: Vec<ParamSpec>,
    ) {
        let Some(s) = &self.param_services else {
            return;
        };
        let settable_names: Vec<String> = settable.iter().map(|p| p.name.clone()).collect();
        let specs: Vec<ParamSpec> = self
            .params
            .effective()
            .into_iter()
            .filter(|(n, _)| !s.registry.has(n) && !settable_names.contains(n))
            .map(|(n, v)| {
                let builtin = RUNTIME_PARAMS
                    .iter()
                    .find(|(k, _)| *k == n)
                    .map(|(_, d)| d.to_string());
                let description = builtin
                    .or_else(|| crate::param_server::describe(docs, &n))
                    .unwrap_or_else(|| {
                        "no description: see the node's configuration rustdoc".to_string()
                    });
                let desc = format!("{description} (read at start-up)");
                ParamSpec::read_only(&n, v, &desc)
            })
            .chain(settable)
            .collect();
        let changes = s.registry.declare(specs);
        s.publish(&changes);
    }

    /// The accepted sets of the node's settable parameters (see
    /// [`Node::declare_read_parameters`]), to apply in the node's loop; `log_level` is
    /// applied by the runtime itself and not sent. Taken once (later calls: `None`).
    pub fn param_changes(&self) -> Option<tokio::sync::mpsc::UnboundedReceiver<ParamChange>> {
        match self.param_changes.lock() {
            Ok(mut g) => g.take(),
            Err(p) => p.into_inner().take(),
        }
    }

    fn with_ros<R>(&self, f: impl FnOnce(&mut ros2_client::Node) -> R) -> Result<R, NodeError> {
        let mut guard = match self.ros.lock() {
            Ok(g) => g,
            Err(poisoned) => poisoned.into_inner(),
        };
        match guard.as_mut() {
            Some(n) => Ok(f(n)),
            None => Err(NodeError::Dds("the node is shut down".into())),
        }
    }

    /// Escape hatch: runs `f` on the underlying ros2-client node.
    pub fn with_ros_node<R>(
        &self,
        f: impl FnOnce(&mut ros2_client::Node) -> R,
    ) -> Result<R, NodeError> {
        self.with_ros(f)
    }

    fn topic(
        &self,
        name: &str,
        type_name: MessageTypeName,
        qos: &Qos,
    ) -> Result<(String, ros2_client::dds::rustdds::Topic), NodeError> {
        let fqn = self.resolver.resolve(name)?;
        let ros_name = Name::parse(&fqn).map_err(|e| {
            NodeError::Name(NameError::Invalid {
                name: fqn.clone(),
                reason: e.to_string(),
            })
        })?;
        let topic = self
            .with_ros(|n| n.create_topic(&ros_name, type_name, &qos.profile()))?
            .map_err(|e| NodeError::Dds(format!("creating topic {fqn}: {e}")))?;
        Ok((fqn, topic))
    }

    /// `qos` with rclcpp's QoS override parameters of the topic `fqn` applied:
    /// `qos_overrides.<fqn>.<publisher|subscription>.<policy>` with policy `reliability`
    /// (`reliable`, `best_effort`), `durability` (`volatile`, `transient_local`),
    /// `history` (`keep_last`, `keep_all`) and `depth` (integer >= 1, keep-last). Each one
    /// set is declared read-only (it applies when the topic is created); a bad value is an
    /// error naming the parameter.
    fn qos_overrides(&self, fqn: &str, end: &str, qos: Qos) -> Result<Qos, NodeError> {
        use ros2_client::qos::{Durability, History, Reliability, WhenFull};
        let prefix = format!("qos_overrides.{fqn}.{end}");
        if !self.params.contains(&prefix) {
            return Ok(qos);
        }
        let p = self.params.subtree(&prefix);
        let mut profile = qos.profile();
        let mut declared = Vec::new();
        let choice = |name: &str, allowed: &[&str]| -> Result<Option<String>, NodeError> {
            if !p.contains(name) {
                return Ok(None);
            }
            let v = p.get_string(name, "")?;
            if allowed.contains(&v.as_str()) {
                Ok(Some(v))
            } else {
                Err(p
                    .invalid(
                        name,
                        format!("must be one of {}, found '{v}'", allowed.join(", ")),
                    )
                    .into())
            }
        };
        if let Some(v) = choice("reliability", &["reliable", "best_effort"])? {
            profile = profile.reliability(if v == "reliable" {
                Reliability::Reliable {
                    when_full: WhenFull::Wait(Duration::from_millis(100)),
                }
            } else {
                Reliability::BestEffort
            });
            declared.push(("reliability", ParamValue::String(v)));
        }
        if let Some(v) = choice("durability", &["volatile", "transient_local"])? {
            profile = profile.durability(if v == "volatile" {
                Durability::Volatile
            } else {
                Durability::TransientLocal
            });
            declared.push(("durability", ParamValue::String(v)));
        }
        if let Some(v) = choice("history", &["keep_last", "keep_all"])? {
            if v == "keep_all" {
                profile = profile.history(History::KeepAll);
            }
            declared.push(("history", ParamValue::String(v)));
        }
        if p.contains("depth") {
            let d = p.get_i64("depth", 10)?;
            if !(1..=i64::from(i32::MAX)).contains(&d) {
                return Err(p
                    .invalid("depth", format!("must be >= 1, found {d}"))
                    .into());
            }
            profile = profile.history(History::KeepLast { depth: d as usize });
            declared.push(("depth", ParamValue::Integer(d)));
        }
        self.declare_parameters(
            declared
                .into_iter()
                .map(|(policy, v)| {
                    ParamSpec::read_only(
                        &format!("{prefix}.{policy}"),
                        v,
                        &format!("QoS override (rclcpp's qos_overrides) of the {end} on {fqn}: {policy}; read when the topic is created"),
                    )
                })
                .collect(),
        );
        Ok(Qos::Custom(profile))
    }

    /// A publisher of `T` on `topic` (resolved and remapped), with `qos` on both the topic
    /// and the writer.
    pub fn publisher<T: RosMessage + Serialize>(
        &self,
        topic: &str,
        qos: Qos,
    ) -> Result<Publisher<T>, NodeError> {
        let fqn = self.resolver.resolve(topic)?;
        let qos = self.qos_overrides(&fqn, "publisher", qos)?;
        let (fqn, t) = self.topic(topic, MessageTypeName::new(T::PACKAGE, T::NAME), &qos)?;
        let inner = self
            .with_ros(|n| n.create_publisher::<T>(&t, Some(qos.profile())))?
            .map_err(|e| NodeError::Dds(format!("creating publisher on {fqn}: {e}")))?;
        Ok(Publisher { inner, topic: fqn })
    }

    /// A subscription to `T` on `topic` (resolved and remapped), with `qos` on both the
    /// topic and the reader.
    pub fn subscription<T: RosMessage + DeserializeOwned + 'static>(
        &self,
        topic: &str,
        qos: Qos,
    ) -> Result<Subscription<T>, NodeError> {
        let fqn = self.resolver.resolve(topic)?;
        let qos = self.qos_overrides(&fqn, "subscription", qos)?;
        let (fqn, t) = self.topic(topic, MessageTypeName::new(T::PACKAGE, T::NAME), &qos)?;
        let inner = self
            .with_ros(|n| n.create_subscription::<Strict<T>>(&t, Some(qos.reader_profile())))?
            .map_err(|e| NodeError::Dds(format!("creating subscription on {fqn}: {e}")))?;
        Ok(Subscription {
            inner,
            topic: fqn,
            drops: self.drops.clone(),
        })
    }

    /// The resolved service name `name`: its fully qualified form and its ros2-client
    /// [`Name`].
    fn service_name(&self, name: &str) -> Result<(String, Name), NodeError> {
        let fqn = self.resolver.resolve(name)?;
        let ros_name = Name::parse(&fqn).map_err(|e| {
            NodeError::Name(NameError::Invalid {
                name: fqn.clone(),
                reason: e.to_string(),
            })
        })?;
        Ok((fqn, ros_name))
    }

    /// A server of the service `name` of type `package/srv/type_name` (e.g. `std_srvs`,
    /// `Empty`), with reliable keep-last-10 volatile QoS.
    pub fn service_server<Req, Resp>(
        &self,
        name: &str,
        package: &str,
        type_name: &str,
    ) -> Result<ServiceServer<Req, Resp>, NodeError>
    where
        Req: Serialize + DeserializeOwned + Clone + 'static,
        Resp: Serialize + DeserializeOwned + 'static,
    {
        let (fqn, ros_name) = self.service_name(name)?;
        let q = Qos::Default.profile();
        let inner = self
            .with_ros(|n| {
                n.create_server::<Wire<Req>, Wire<Resp>>(
                    ServiceMapping::Enhanced,
                    &ros_name,
                    &ServiceTypeName::new(package, type_name),
                    q.clone(),
                    q.clone(),
                )
            })?
            .map_err(|e| NodeError::Dds(format!("creating service {fqn}: {e}")))?;
        Ok(ServiceServer {
            inner,
            service: fqn,
        })
    }

    /// A client of the service `name` of type `package/srv/type_name`.
    pub fn service_client<Req, Resp>(
        &self,
        name: &str,
        package: &str,
        type_name: &str,
    ) -> Result<ServiceClient<Req, Resp>, NodeError>
    where
        Req: Serialize + DeserializeOwned + Clone + 'static,
        Resp: Serialize + DeserializeOwned + 'static,
    {
        let (fqn, ros_name) = self.service_name(name)?;
        let q = Qos::Default.profile();
        let inner = self
            .with_ros(|n| {
                n.create_client::<Wire<Req>, Wire<Resp>>(
                    ServiceMapping::Enhanced,
                    &ros_name,
                    &ServiceTypeName::new(package, type_name),
                    q.clone(),
                    q.clone(),
                )
            })?
            .map_err(|e| NodeError::Dds(format!("creating client of {fqn}: {e}")))?;
        Ok(ServiceClient {
            inner,
            service: fqn,
        })
    }

    /// The node's parameters (from `--params-file` and `-p`, for this node's name).
    pub fn params(&self) -> &Parameters {
        &self.params
    }

    /// The node's base name.
    pub fn name(&self) -> &str {
        self.resolver.node_name()
    }

    /// The node's namespace (`/` or `/robot1`).
    pub fn namespace(&self) -> &str {
        self.resolver.namespace()
    }

    /// The parameters that the node's `--params-file`s hold for another node `node_name`
    /// of the same namespace (its sections, wildcards included; `-p` overrides are left
    /// out), for a check across layers at start-up.
    pub fn file_params_of(&self, node_name: &str) -> Parameters {
        let ns = self.resolver.namespace().trim_end_matches('/');
        Parameters::resolve(&self.param_files, &format!("{ns}/{node_name}"), node_name)
    }

    /// The fully qualified node name (`/robot1/eslas_sim`).
    pub fn fqn(&self) -> String {
        self.resolver.node_fqn()
    }

    /// Resolves a topic or service name as this node would (`odom` -> `/robot1/odom`).
    pub fn resolve(&self, name: &str) -> Result<String, NodeError> {
        Ok(self.resolver.resolve(name)?)
    }

    /// The DDS environment the node was created with.
    pub fn dds_env(&self) -> DdsEnv {
        self.env
    }

    /// The current time: sim time (parameter `use_sim_time: true`, from `/clock`; zero
    /// before the first message) or wall time.
    pub fn now(&self) -> Time {
        self.clock.now()
    }

    /// The node's clock (cloneable, for tasks).
    pub fn clock(&self) -> Clock {
        self.clock.clone()
    }

    /// Does the node use sim time?
    pub fn use_sim_time(&self) -> bool {
        self.clock.use_sim_time()
    }

    /// The node's logger (cloneable, for tasks).
    pub fn logger(&self) -> Logger {
        self.logger.clone()
    }

    /// Logs to stderr and `/rosout` (the `ros_info!`... macros call this).
    pub fn log(&self, level: LogLevel, msg: &str, file: &str, line: u32) {
        self.logger.log(level, msg, file, line);
    }

    /// Logs at info level.
    pub fn info(&self, msg: &str) {
        self.logger.info(msg);
    }
    /// Logs at warn level.
    pub fn warn(&self, msg: &str) {
        self.logger.warn(msg);
    }
    /// Logs at error level.
    pub fn error(&self, msg: &str) {
        self.logger.error(msg);
    }
    /// Logs at debug level.
    pub fn debug(&self, msg: &str) {
        self.logger.debug(msg);
    }

    /// Counts a message the node drops on `topic` for `reason` and logs it rate-limited
    /// (the first, then the 2nd, 4th, 8th, ...: [`DropLog::record`]).
    pub fn drop_message(&self, topic: &str, reason: DropReason, detail: &str) {
        self.drops.record(topic, reason, detail);
    }

    /// A handle that counts into the node's drops from another task.
    pub fn drop_counter(&self) -> Drops {
        self.drops.clone()
    }

    /// Adds the counts of `other` (e.g. a lockstep join's drops) to the node's.
    pub fn merge_drops(&self, other: &DropLog) {
        match self.drops.log.lock() {
            Ok(mut g) => g.merge(other),
            Err(poisoned) => poisoned.into_inner().merge(other),
        }
    }

    /// The messages dropped so far, per topic and reason (by the subscriptions, which drop
    /// undecodable and invalid samples, and by [`Node::drop_message`]).
    pub fn drops(&self) -> DropLog {
        self.drops.snapshot()
    }

    /// Logs the drop counts (warn if any, else info) and writes them to `drops_file` if
    /// set; [`Node::shutdown`] calls it.
    pub fn report_drops(&self) {
        let d = self.drops();
        let line = format!("dropped messages: {}", d.summary());
        if d.total() > 0 {
            self.warn(&line);
        } else {
            self.info(&line);
        }
        if let Some(f) = &self.drops_file {
            if let Err(e) = std::fs::write(f, d.to_json(&self.fqn())) {
                self.error(&format!("cannot write {}: {e}", f.display()));
            }
        }
    }

    /// Logs a warning for every parameter that was set but never read (call after reading
    /// the configuration: it catches typos in parameter files).
    pub fn warn_unused_params(&self) {
        for n in self.params.unused() {
            // QoS overrides are read when their topic is created, which may be later; one
            // for a topic the node never creates is ignored, as in rclcpp.
            if n != "use_sim_time" && !n.starts_with("qos_overrides.") {
                let src = self
                    .params
                    .get(&n)
                    .map(|p| p.source.to_string())
                    .unwrap_or_default();
                self.logger
                    .warn(&format!("parameter '{n}' ({src}) is not used by this node"));
            }
        }
    }

    fn drop_ros_node(&mut self) {
        let node = match self.ros.lock() {
            Ok(mut g) => g.take(),
            Err(poisoned) => poisoned.into_inner().take(),
        };
        drop(node);
        if let Some(t) = self.clock_task.take() {
            t.abort();
        }
        if let Some(t) = self.param_task.take() {
            t.abort();
        }
    }

    /// Stops the spinner and the `/clock` task, withdraws the node from
    /// `ros_discovery_info` and drops the DDS participant, so that peers see the node leave.
    /// The DDS stack's teardown errors (harmless "Cannot remove Writer/Reader") are
    /// silenced first ([`crate::log::quiet_dds_teardown`]) unless `RUST_LOG` is set.
    pub async fn shutdown(mut self) {
        self.report_drops();
        crate::log::quiet_dds_teardown();
        let _ = self.with_ros(|n| n.stop_spinner());
        if let Some(s) = self.spinner.take() {
            let _ = tokio::time::timeout(Duration::from_secs(2), s).await;
        }
        self.drop_ros_node();
    }
}

impl Drop for Node {
    fn drop(&mut self) {
        if let Some(s) = self.spinner.take() {
            s.abort();
        }
        self.drop_ros_node();
    }
}

async fn follow_clock(sub: Subscription<ClockMsg>, setter: SimTimeSetter) {
    loop {
        let msg = sub.recv().await;
        setter.set(msg.clock);
    }
}

/// The signal (SIGUSR1) that stops a node like SIGTERM but without its last save of
/// knowledge: `ctf.sh` sends it to the layers when a node of the set died or hung, so
/// that every knowledge file keeps the last common checkpoint (a consistent set).
pub const NO_LAST_SAVE: &str = "SIGUSR1";

/// Resolves on SIGINT (Ctrl-C), SIGTERM or SIGUSR1 ([`NO_LAST_SAVE`]) and returns the
/// signal's name. Create it once,
/// pinned, before the node's loop: `let mut stop = std::pin::pin!(shutdown_signal());`.
pub async fn shutdown_signal() -> &'static str {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        match (
            signal(SignalKind::interrupt()),
            signal(SignalKind::terminate()),
            signal(SignalKind::user_defined1()),
        ) {
            (Ok(mut int), Ok(mut term), Ok(mut usr1)) => {
                tokio::select! {
                    _ = int.recv() => "SIGINT",
                    _ = term.recv() => "SIGTERM",
                    _ = usr1.recv() => NO_LAST_SAVE,
                }
            }
            _ => {
                let _ = tokio::signal::ctrl_c().await;
                "SIGINT"
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
        "SIGINT"
    }
}

/// The whole `main` of a node binary: parses the command line, creates the node (named
/// `default_name` unless `-r __node:=` says otherwise), runs `run`, logs its error, and shuts
/// the node down so that peers see it leave. Exit codes: 0 done, 1 failure, 2 bad command
/// line.
///
/// The node binaries run it on tokio's `current_thread` runtime: RustDDS moves every
/// sample through its own event-loop thread anyway, and a second tokio worker only adds
/// thread wake-ups per message. Measured in `launch_scripts/bench_dds.sh --pushes 3`,
/// three interleaved pairs: 79.3 / 87.3 / 86.4x against 69.2 / 75.9 / 81.0x real time with
/// the multi-thread runtime, 12 % less CPU per tick (docs/benchmarks.md). A node whose
/// work blocks for long (AMAF's inline learning pass in lockstep) only delays the
/// spinner's parameter services meanwhile; DDS traffic runs on RustDDS's threads.
///
/// ```no_run
/// # async fn run(_node: &eslas_runtime::Node) -> Result<(), String> { Ok(()) }
/// #[tokio::main(flavor = "current_thread")]
/// async fn main() -> std::process::ExitCode {
///     eslas_runtime::run_node("my_node", run).await
/// }
/// ```
pub async fn run_node<F>(default_name: &str, run: F) -> std::process::ExitCode
where
    F: AsyncFnOnce(&Node) -> Result<(), String>,
{
    use std::process::ExitCode;
    let args = match RosArgs::from_env() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{default_name}: {e}");
            return ExitCode::from(2);
        }
    };
    let node = match Node::new(default_name, &args) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("{default_name}: {e}");
            return ExitCode::FAILURE;
        }
    };
    let code = match run(&node).await {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            node.error(&e);
            ExitCode::FAILURE
        }
    };
    node.shutdown().await;
    code
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(vars: &[(&str, &str)]) -> Result<DdsEnv, NodeError> {
        let owned: Vec<(String, String)> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        DdsEnv::from_vars(|k| owned.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone()))
    }

    #[test]
    fn dds_environment() {
        assert_eq!(
            env(&[]).unwrap(),
            DdsEnv {
                domain_id: 0,
                range: DiscoveryRange::Subnet
            }
        );
        assert_eq!(env(&[("ROS_DOMAIN_ID", "42")]).unwrap().domain_id, 42);
        assert_eq!(env(&[("ROS_DOMAIN_ID", "")]).unwrap().domain_id, 0);
        assert!(env(&[("ROS_DOMAIN_ID", "233")])
            .unwrap_err()
            .to_string()
            .contains("ROS_DOMAIN_ID"));
        assert!(env(&[("ROS_DOMAIN_ID", "x")]).is_err());
        assert_eq!(
            env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "localhost")])
                .unwrap()
                .range,
            DiscoveryRange::Localhost
        );
        assert_eq!(
            env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")])
                .unwrap()
                .range,
            DiscoveryRange::Off
        );
        assert_eq!(
            env(&[("ROS_LOCALHOST_ONLY", "1")]).unwrap().range,
            DiscoveryRange::Localhost
        );
        assert_eq!(
            env(&[
                ("ROS_LOCALHOST_ONLY", "1"),
                ("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
            ])
            .unwrap()
            .range,
            DiscoveryRange::Localhost
        );
        assert!(env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "PLANET")]).is_err());
    }
}
