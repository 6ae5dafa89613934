/*
 * mqI: the message-queue helper each snarpy brain runs as a subprocess.
 *
 * usage: mqi [-p PREFIX] AGENT Q1 Q2
 *
 * AGENT is 0 (higher brain) or 1 (lower brain); Q1 and Q2 are positive queue
 * identifiers, mapped to the POSIX queues /PREFIX.Q1 and /PREFIX.Q2 (PREFIX is
 * "snarpy" unless -p gives another).  Agent 0 sends on Q1 and receives on Q2;
 * agent 1 the reverse.  Requests arrive on stdin and replies leave on stdout in
 * the framing of PROTOCOL.md, next to this file.
 *
 * Every message on a queue starts with a 9-byte header: one type byte and the
 * sender helper's 8-byte nonce.  H (hello) carries the sender's pid and start
 * time, C and D carry a chunk of a message (D ends it), B (bye) says the sender
 * has shut down.  Data is only accepted from the peer whose hello was seen, so a
 * message left on a queue by an earlier run is never delivered to a new one, and
 * the peer's death is noticed by watching its pid.
 *
 * This file speaks the request protocol; queue.c carries the frames (helper.h).
 * All state lives in one struct helper, passed to every function; the only
 * global is the signal flag a handler must be able to set.
 */
#include "helper.h"

static volatile sig_atomic_t stop_signal;

static void on_signal(int sig) { stop_signal = sig; }

long long now_ms(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (long long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

bool buf_reserve(struct buf *b, size_t extra)
{
	if (b->len + extra <= b->cap)
		return true;
	size_t cap = b->cap ? b->cap : 4096;
	while (cap < b->len + extra)
		cap *= 2;
	char *p = realloc(b->data, cap);
	if (!p)
		return false;
	b->data = p;
	b->cap = cap;
	return true;
}

void buf_drop(struct buf *b, size_t n)
{
	memmove(b->data, b->data + n, b->len - n);
	b->len -= n;
}

void cleanup_and_exit(struct helper *h, int status)
{
	frames_close(h);
	_exit(status);
}

/* The whole of a reply frame goes out or the helper exits: never half a frame. */
static void write_all(struct helper *h, const char *p, size_t n)
{
	while (n > 0) {
		ssize_t w = write(STDOUT_FILENO, p, n);
		if (w < 0 && errno == EINTR && !stop_signal)
			continue;
		if (w <= 0)
			cleanup_and_exit(h, 0); /* nobody is reading our replies: the parent is gone */
		p += w;
		n -= (size_t)w;
	}
}

void reply(struct helper *h, const char *fmt, ...)
{
	char line[512];
	va_list ap;
	va_start(ap, fmt);
	int n = vsnprintf(line, sizeof line - 1, fmt, ap);
	va_end(ap);
	if (n < 0)
		n = 0;
	if ((size_t)n > sizeof line - 2)
		n = sizeof line - 2;
	line[n++] = '\n';
	write_all(h, line, (size_t)n);
}

/* Header and body leave in one write, so in one frame. */
static void reply_message(struct helper *h, const char *data, size_t len)
{
	char head[32];
	int n = snprintf(head, sizeof head, "MSG %zu\n", len);
	h->reply.len = 0;
	if (!buf_reserve(&h->reply, (size_t)n + len)) {
		reply(h, "ERR out of memory delivering a %zu-byte message", len);
		return;
	}
	memcpy(h->reply.data, head, (size_t)n);
	if (len)
		memcpy(h->reply.data + n, data, len);
	write_all(h, h->reply.data, (size_t)n + len);
}

/* Answer a waiting RECEIVE or QUERY once it can be answered. */
static void finish_wait(struct helper *h)
{
	if (h->pending != RECEIVING && h->pending != QUERYING)
		return;
	drain_incoming(h);
	bool timed_out = h->deadline_ms >= 0 && now_ms() >= h->deadline_ms;
	if (h->pending == QUERYING && (h->hand_ready || h->asm_.len > 0)) {
		h->pending = IDLE;
		reply(h, "YES");
	} else if (h->hand_ready) {
		h->hand_ready = false;
		h->pending = IDLE;
		reply_message(h, h->hand.data, h->hand.len);
	} else if (h->peer.gone && h->asm_.len == 0) {
		h->pending = IDLE;
		reply(h, "GONE %s", h->peer.gone_why);
	} else if (timed_out) {
		reply(h, h->pending == QUERYING ? "NO" : "TIMEOUT");
		h->pending = IDLE;
	}
}

/* --- one handler per request; each is given the text after the request's word --- */

/* SEND n: false when the n bytes after the line have not all arrived yet. */
static bool handle_send(struct helper *h, const char *arg, size_t line_len)
{
	char *end;
	errno = 0;
	long n = strtol(arg, &end, 10);
	if (!isdigit((unsigned char)arg[0]) || *end || errno) {
		buf_drop(&h->in_req, line_len + 1);
		reply(h, "ERR SEND wants a byte count from 0 to %ld, got '%.40s'", MAX_MESSAGE, arg);
		return true;
	}
	if (n > MAX_MESSAGE) { /* its bytes follow: read and discard them, never run them */
		buf_drop(&h->in_req, line_len + 1);
		h->skip = (size_t)n;
		reply(h, "ERR SEND of %ld bytes refused: a message is at most %ld bytes", n,
		      MAX_MESSAGE);
		return true;
	}
	if (h->in_req.len < line_len + 1 + (size_t)n) {
		if (h->stdin_eof) {
			reply(h, "ERR end of input inside a %ld-byte SEND", n);
			h->in_req.len = 0;
		}
		return false;
	}
	h->out_msg.len = 0;
	if (!buf_reserve(&h->out_msg, (size_t)n)) {
		buf_drop(&h->in_req, line_len + 1 + (size_t)n);
		reply(h, "ERR out of memory for a %ld-byte message", n);
		return true;
	}
	memcpy(h->out_msg.data, h->in_req.data + line_len + 1, (size_t)n);
	h->out_msg.len = (size_t)n;
	buf_drop(&h->in_req, line_len + 1 + (size_t)n);
	check_peer(h);
	if (h->peer.gone) {
		reply(h, "GONE %s", h->peer.gone_why);
		return true;
	}
	h->pending = SENDING;
	h->out_off = 0;
	pump_outgoing(h);
	return true;
}

/* The wait of a RECEIVE ms or QUERY ms; false (after an ERR) if ms is not a number. */
static bool parse_wait(struct helper *h, const char *word, const char *arg)
{
	char *end;
	errno = 0;
	long long ms = strtoll(arg, &end, 10);
	if (!isdigit((unsigned char)arg[0]) || *end || errno || ms > MAX_WAIT_MS) {
		reply(h, "ERR %s wants a wait in milliseconds from 0 to %lld, got '%.40s'", word,
		      MAX_WAIT_MS, arg);
		return false;
	}
	h->deadline_ms = now_ms() + ms;
	return true;
}

/* RECEIVE [ms] and QUERY [ms]: arg is NULL without a wait.  A RECEIVE without one waits
 * for ever; a QUERY without one answers at once. */
static void handle_wait(struct helper *h, enum pending what, const char *arg)
{
	h->deadline_ms = what == QUERYING ? now_ms() : -1;
	if (arg && !parse_wait(h, what == QUERYING ? "QUERY" : "RECEIVE", arg))
		return;
	h->pending = what;
	check_peer(h);
	finish_wait(h);
}

static void handle_shutdown(struct helper *h)
{
	reply(h, "BYE");
	cleanup_and_exit(h, 0);
}

/* Throw away what a refused SEND or an over-long line left; true while that goes on. */
static bool discard_input(struct helper *h)
{
	if (h->skip > 0) {
		size_t n = h->in_req.len < h->skip ? h->in_req.len : h->skip;
		buf_drop(&h->in_req, n);
		h->skip -= n;
	}
	if (h->skip == 0 && h->skip_line) {
		char *nl = memchr(h->in_req.data, '\n', h->in_req.len);
		buf_drop(&h->in_req, nl ? (size_t)(nl - h->in_req.data) + 1 : h->in_req.len);
		h->skip_line = !nl;
	}
	return h->skip > 0 || h->skip_line;
}

/* Parse one request from the stdin buffer; false if it needs more bytes. */
static bool handle_request(struct helper *h)
{
	if (discard_input(h) || h->in_req.len == 0)
		return false;
	char *nl = memchr(h->in_req.data, '\n', h->in_req.len);
	size_t line_len = nl ? (size_t)(nl - h->in_req.data) : h->in_req.len;
	if (line_len > MAX_LINE) { /* one ERR, and the rest of the line goes unread */
		reply(h, "ERR request line longer than %d bytes", MAX_LINE);
		h->skip_line = true;
		return true;
	}
	if (!nl)
		return false;
	if (memchr(h->in_req.data, '\0', line_len)) { /* a request is exactly its word */
		reply(h, "ERR a request line holds a NUL byte");
		buf_drop(&h->in_req, line_len + 1);
		return true;
	}
	char line[MAX_LINE + 1];
	memcpy(line, h->in_req.data, line_len);
	line[line_len] = '\0';
	if (line_len && line[line_len - 1] == '\r')
		line[line_len - 1] = '\0';

	if (strncmp(line, "SEND ", 5) == 0)
		return handle_send(h, line + 5, line_len);
	buf_drop(&h->in_req, line_len + 1);
	if (strcmp(line, "RECEIVE") == 0)
		handle_wait(h, RECEIVING, NULL);
	else if (strncmp(line, "RECEIVE ", 8) == 0)
		handle_wait(h, RECEIVING, line + 8);
	else if (strcmp(line, "QUERY") == 0)
		handle_wait(h, QUERYING, NULL);
	else if (strncmp(line, "QUERY ", 6) == 0)
		handle_wait(h, QUERYING, line + 6);
	else if (strcmp(line, "SHUTDOWN") == 0)
		handle_shutdown(h);
	else if (line[0])
		reply(h, "ERR unknown request '%.40s' (SEND n, RECEIVE [ms], QUERY [ms], SHUTDOWN)", line);
	return true;
}

static void read_stdin(struct helper *h)
{
	if (!buf_reserve(&h->in_req, 65536)) {
		reply(h, "ERR out of memory reading requests");
		cleanup_and_exit(h, 1);
	}
	ssize_t n = read(STDIN_FILENO, h->in_req.data + h->in_req.len, 65536);
	if (n < 0 && (errno == EINTR || errno == EAGAIN))
		return;
	if (n <= 0) {
		h->stdin_eof = true;
		return;
	}
	h->in_req.len += (size_t)n;
}

static long parse_id(const char *s, const char *what)
{
	char *end;
	errno = 0;
	long v = strtol(s, &end, 10);
	if (!isdigit((unsigned char)s[0]) || *end || errno || v <= 0 || v > INT_MAX) {
		fprintf(stderr, "mqi: %s must be a positive integer, got '%s'\n", what, s);
		exit(2);
	}
	return v;
}

static void usage(void)
{
	fprintf(stderr, "usage: mqi [-p PREFIX] AGENT Q1 Q2\n"
			"       mqi -t zmq (-l ENDPOINT | -c ENDPOINT) [-k KEYFILE] AGENT\n"
			"       mqi -K KEYFILE\n"
			"  AGENT 0 (higher brain) sends on Q1, receives on Q2; 1 the reverse.\n"
			"  Q1, Q2: positive queue identifiers, queue names /PREFIX.Q (default "
			"prefix snarpy).\n"
			"  -t zmq: over ZeroMQ, listening (-l) or connecting (-c), e.g. "
			"tcp://127.0.0.1:5555 or ipc:///tmp/run; -k: CURVE keys made by -K.\n"
			"  Requests on stdin: SEND n<newline>n bytes | RECEIVE [ms] | QUERY [ms] | "
			"SHUTDOWN\n");
	exit(2);
}

static _Noreturn void bad_args(const char *fmt, const char *what)
{
	fprintf(stderr, "mqi: ");
	fprintf(stderr, fmt, what);
	fprintf(stderr, "\n");
	exit(2);
}

static long parse_agent(const char *a)
{
	if (strcmp(a, "0") != 0 && strcmp(a, "1") != 0)
		bad_args("AGENT must be 0 (higher brain) or 1 (lower brain), got '%s'", a);
	return a[0] - '0';
}

/* mqi [-p PREFIX] AGENT Q1 Q2: the queue names. */
static long parse_queue_args(struct helper *h, const char *prefix, int argc, char **argv)
{
	if (h->endpoint || h->keyfile)
		bad_args("%s go with -t zmq", "-l, -c and -k");
	if (argc - optind != 3)
		usage();
	long agent = parse_agent(argv[optind]);
	long q1 = parse_id(argv[optind + 1], "Q1"), q2 = parse_id(argv[optind + 2], "Q2");
	if (q1 == q2)
		bad_args("Q1 and Q2 must differ, both are %s", argv[optind + 1]);
	if (!*prefix || strchr(prefix, '/') || strlen(prefix) > 200)
		bad_args("PREFIX must be a non-empty name without '/', got '%s'", prefix);
	snprintf(h->out_name, sizeof h->out_name, "/%s.%ld", prefix, agent == 0 ? q1 : q2);
	snprintf(h->in_name, sizeof h->in_name, "/%s.%ld", prefix, agent == 0 ? q2 : q1);
	h->t = &queue_transport;
	return agent;
}

/* mqi -t zmq (-l|-c) ENDPOINT [-k KEYFILE] AGENT */
static long parse_zmq_args(struct helper *h, int argc, char **argv)
{
	if (!zmq_transport)
		bad_args("-t zmq: %s", NO_ZMQ);
	if (!h->endpoint)
		bad_args("%s needs -l ENDPOINT (listen) or -c ENDPOINT (connect)", "-t zmq");
	if (strlen(h->endpoint) >= sizeof h->out_name)
		bad_args("ENDPOINT is too long: '%.60s'", h->endpoint);
	if (argc - optind != 1)
		usage();
	snprintf(h->out_name, sizeof h->out_name, "%s", h->endpoint);
	snprintf(h->in_name, sizeof h->in_name, "%s", h->endpoint);
	h->t = zmq_transport;
	return parse_agent(argv[optind]);
}

/* The command line: fills in the transport and the names, or exits 2 saying why. */
static long parse_args(struct helper *h, int argc, char **argv)
{
	const char *prefix = "snarpy", *transport = "queue";
	int opt, ends = 0;
	while ((opt = getopt(argc, argv, "p:t:l:c:k:K:h")) != -1) {
		if (opt == 'p')
			prefix = optarg;
		else if (opt == 't')
			transport = optarg;
		else if (opt == 'l' || opt == 'c') {
			h->endpoint = optarg;
			h->listen = opt == 'l';
			ends++;
		} else if (opt == 'k')
			h->keyfile = optarg;
		else if (opt == 'K')
			exit(zmq_make_keyfile(optarg));
		else
			usage();
	}
	if (ends > 1)
		bad_args("%s: one of -l and -c, once", "-t zmq");
	if (strcmp(transport, "zmq") == 0)
		return parse_zmq_args(h, argc, argv);
	if (strcmp(transport, "queue") != 0)
		bad_args("unknown transport '%s' (queue or zmq)", transport);
	return parse_queue_args(h, prefix, argc, argv);
}

static void set_signals(void)
{
	struct sigaction sa = {.sa_handler = on_signal};
	sigemptyset(&sa.sa_mask);
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGHUP, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);
}

/* How long poll may sleep: forever when idle, a tick while something waits, ms. */
static int poll_timeout(const struct helper *h)
{
	int timeout = -1;
	if (h->pending != IDLE || h->hello_pending || h->t->heartbeats)
		timeout = TICK_MS < HEARTBEAT_MS ? TICK_MS : HEARTBEAT_MS;
	if ((h->pending == RECEIVING || h->pending == QUERYING) && h->deadline_ms >= 0) {
		long long left = h->deadline_ms - now_ms();
		if (left < 0)
			left = 0;
		if (left < timeout)
			timeout = (int)left;
	}
	return timeout;
}

/* Where only one thing can move the helper on, wait in that call alone: poll and then
 * the call would cost a system call more on every wake-up.  Idle, that is a request
 * (read ahead of a RECEIVE is not needed: the queue keeps what comes); with a RECEIVE or
 * QUERY waiting and nothing in hand, a frame, a tick at a time as poll would wait (stdin
 * is looked at every LOOK_MS: requests sent meanwhile are answered in turn anyway, and
 * an end of input mid-request is seen that soon).  False where poll must watch more:
 * the hello or a SEND still going out, heartbeats, a transport that cannot. */
static bool wait_on_one(struct helper *h)
{
	if (!h->t->recv_wait || h->t->heartbeats || h->hello_pending || h->stdin_eof)
		return false;
	if (h->pending == IDLE) {
		read_stdin(h);
		return true;
	}
	if ((h->pending != RECEIVING && h->pending != QUERYING) || h->hand_ready)
		return false;
	int timeout = poll_timeout(h);
	ssize_t n = h->t->recv_wait(h, h->frame, (size_t)h->in_size,
				    timeout < LOOK_MS ? timeout : LOOK_MS);
	if (n >= 0)
		take_incoming(h, h->frame, (size_t)n);
	else if (errno == ETIMEDOUT) {
		check_peer(h);
		struct pollfd in = {.fd = STDIN_FILENO, .events = POLLIN};
		if (poll(&in, 1, 0) > 0)
			read_stdin(h);
		if (h->stdin_eof)
			cleanup_and_exit(h, 0); /* the parent went away mid-request */
	} else if (errno != EINTR) {
		fprintf(stderr, "mqi: receive on %s: %s\n", h->in_name, strerror(errno));
		cleanup_and_exit(h, 1);
	}
	finish_wait(h);
	return true;
}

/* Wait for stdin, a frame coming in or room for one going out, and act on it. */
static void wait_and_move(struct helper *h)
{
	if (wait_on_one(h))
		return;
	bool out = h->hello_pending || h->pending == SENDING, ready[3];
	int n = h->t->wait(h, !h->hand_ready, out, poll_timeout(h), ready);
	if (n < 0 && errno != EINTR) {
		fprintf(stderr, "mqi: poll: %s\n", strerror(errno));
		cleanup_and_exit(h, 1);
	}
	if (n <= 0 || h->t->heartbeats)
		check_peer(h);
	if (ready[0])
		read_stdin(h);
	if (h->stdin_eof && h->pending != IDLE)
		cleanup_and_exit(h, 0); /* the parent went away mid-request */
	if (ready[1])
		drain_incoming(h);
	if (out || h->t->heartbeats) {
		check_peer(h);
		pump_outgoing(h);
	}
	finish_wait(h);
}

int main(int argc, char **argv)
{
	static struct helper helper = {.out = (mqd_t)-1, .in = (mqd_t)-1, .in_wait = (mqd_t)-1};
	struct helper *h = &helper;
	long agent = parse_args(h, argc, argv);
	set_signals();
	frames_set_up(h);
	reply(h, "READY %ld %s %s %ld", agent, h->out_name, h->in_name, h->out_size);
	for (;;) {
		if (stop_signal)
			cleanup_and_exit(h, 128 + stop_signal);
		while (h->pending == IDLE && h->in_req.len > 0 && handle_request(h))
			;
		if (h->pending == IDLE && h->stdin_eof)
			cleanup_and_exit(h, 0);
		wait_and_move(h);
	}
}
