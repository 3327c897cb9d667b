#pragma once
// Every limit the daemon enforces, named once. A request that exceeds one gets a clear 4xx/503
// problem+json answer; none of them can crash the daemon.
#include "json/strict_json.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>

namespace adh::server::limits {

// HTTP transport
inline constexpr std::size_t kMaxBodyBytes = 1u << 20;          // 1 MiB request body -> 413
// POST /v1/import carries a results bundle with its snapshots (base64): a caller the headers show
// may write (any, on a daemon without a token) may send this much, by Content-Length or chunked
// alike. The body is streamed to a file under the data directory, never buffered in memory, and
// only after the headers passed the handler's Host, Origin and token checks; at most
// kMaxConcurrentUploads bodies stream at once (-> 503 with Retry-After).
inline constexpr std::size_t kMaxImportBodyBytes = 512u << 20;  // 512 MiB -> 413
inline constexpr int kMaxConcurrentUploads = 2;
inline constexpr std::chrono::seconds kUploadReadTimeout{600};  // 512 MiB at ~1 MB/s
inline constexpr std::size_t kMaxHeaderBytes = 16u << 10;       // 16 KiB of request headers -> 431
inline constexpr std::size_t kMaxTargetBytes = 4u << 10;        // 4 KiB request target -> 414

// JSON bodies. A valid job spec nests 2 levels of objects (a sweep request 3): 64 leaves room for any
// future schema, and the parser stops at it while reading, so no deep body reaches anything
// recursive (validation, dump, destruction) -> 400.
// The same limit holds for every JSON the daemon reads from outside (json/strict_json.hpp).
inline constexpr std::size_t kMaxJsonDepth = json_io::kMaxJsonDepth;
inline constexpr std::size_t kMaxFieldErrors = json_io::kMaxFieldErrors;  // a problem lists at most this many bad fields
inline constexpr std::chrono::seconds kHeaderTimeout{10};       // from connect (or the last answer) to the end of the headers
inline constexpr std::chrono::seconds kReadTimeout{30};         // the body must arrive in this time after the headers
inline constexpr std::chrono::seconds kWriteTimeout{60};        // a response must be taken in this time
inline constexpr std::chrono::seconds kLingerTimeout{2};        // after a refused request, drain input this long
inline constexpr std::size_t kLingerMaxBytes = 8u << 20;        // ... or this many bytes, then close
inline constexpr std::chrono::seconds kTlsHandshakeTimeout{10}; // https: from connect to the end of the TLS handshake
inline constexpr std::chrono::seconds kTlsShutdownTimeout{2};   // https: wait this long for the peer's close_notify
inline constexpr std::chrono::seconds kSseMaxDuration{24 * 3600};  // one event stream stays open at most this
inline constexpr std::chrono::milliseconds kSsePollInterval{250};  // how often an event stream checks progress
inline constexpr std::chrono::seconds kSseKeepAlive{15};        // comment line to keep proxies from closing
inline constexpr std::chrono::seconds kSseReauthInterval{5};    // an open stream's token is checked again this often
// The queue forecast is made at most this often and shared by every reader (120 streams on one
// queued job in a 10 000-job queue recomputed it several times a second each: /healthz took 1 s).
inline constexpr std::chrono::milliseconds kForecastShareInterval{1000};
// A shared forecast is made again sooner when the running jobs' ETAs have moved by more than this
// share of what it was made with, plus the slack (what GET /v1/jobs promises to be within).
inline constexpr double kForecastEtaTolerance = 0.05;
inline constexpr double kForecastEtaSlack_s = 1.0;
inline constexpr int kMaxConnections = 512;                     // open sockets; more are refused at accept
// Per remote address, so one slow or idle client (slowloris) cannot take every slot; with the
// header deadline above, a slot it holds without sending a request is back in kHeaderTimeout.
inline constexpr int kMaxConnectionsPerClient = 32;
inline constexpr std::chrono::milliseconds kAcceptBackoff{100};  // pause after a failed accept (EMFILE): no spinning
inline constexpr std::chrono::seconds kAcceptLogInterval{10};    // at most one log line per reason this often
inline constexpr int kMaxEventStreams = 128;                    // concurrent SSE streams -> 503
inline constexpr int kHandlerThreads = 4;                       // run request handlers (SQLite, EOS) off the I/O threads
// The response cache of the read routes (http/response_cache.hpp): at most this many answers
// and bytes (a 100-row listing page of depositions is about 80 kB).
inline constexpr std::size_t kMaxCachedResponses = 1024;
inline constexpr std::size_t kMaxCachedResponseBytes = 64u << 20;

// Jobs
inline constexpr std::size_t kMaxQueuedJobs = 10000;            // waiting jobs; a submit beyond -> 503
inline constexpr std::size_t kMaxSweepJobs = 1000;              // jobs one sweep may expand to -> 422
inline constexpr int kMaxWorkers = 256;
// Added to the simulation worker threads' niceness (worker_nice, --worker-nice; 0 to 19): a
// request's thread then takes a core from a simulation at once instead of sharing it, and a
// simulation alone on a core runs as fast as before (docs/performance.md, the read path).
inline constexpr int kDefaultWorkerNice = 10;
// A job expected to run longer than this is refused at submission unless the admin raises it
// (--max-expected-wall-s, 0 for none): 30 days, a month of one worker.
inline constexpr double kDefaultMaxExpectedWall_s = 30.0 * 86400.0;
// Restart files of running depositions (checkpoint_interval_s, --checkpoint-interval-s): one every
// five minutes by default, so a crash costs at most that much of a run; a file holds about 0.75 kB
// a sphere (59 kB for the 80-sphere bed of restart_test), some 150 MB for a 200 000-sphere bed: a
// write of seconds every five minutes. At least a second, at most a day (0: none).
inline constexpr double kDefaultCheckpointInterval_s = 300.0;
inline constexpr double kMinCheckpointInterval_s = 1.0;
inline constexpr double kMaxCheckpointInterval_s = 86400.0;
// The queue forecast counts no job longer than this, and says no start or finish later than it
// from now (a spec expected to take 1e299 s forecast the year -219 246 529): 100 years.
inline constexpr double kForecastHorizon_s = 100.0 * 365.25 * 86400.0;
inline constexpr int kMaxWorkerNice = 19;                       // Linux's lowest priority
inline constexpr int kMaxAttempts = 3;                          // a job that was running at this many crashes fails
// While the ledger cannot be written (disk full), workers hold their jobs and retry this often.
inline constexpr std::chrono::milliseconds kStoreRetryInterval{1000};

// Pagination
inline constexpr int kDefaultPageSize = 100;
inline constexpr int kMaxPageSize = 1000;
inline constexpr int kMaxCsvRows = 100000;                      // one CSV answer holds at most this many rows

// EOS endpoint
inline constexpr int kDefaultEosPoints = 41;
inline constexpr int kMaxEosPoints = 2001;

// Shutdown
inline constexpr std::chrono::seconds kDefaultDrainTimeout{20}; // wait for running jobs, then re-queue them

}  // namespace adh::server::limits
