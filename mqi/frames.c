/*
 * frames.c: messages as frames, whatever carries them.  Every frame starts with a
 * 9-byte header, a type byte and the sending helper's nonce: H (hello: pid and start
 * time), C and D (a chunk of a message, D the last), B (bye), P (a heartbeat, zmq only).
 * Data is accepted only from the peer whose hello was seen; the transport says whether
 * that peer still lives.
 */
#include "helper.h"

static void fill_header(struct helper *h, char type)
{
	h->frame[0] = type;
	memcpy(h->frame + 1, h->nonce, 8);
}

/* Start time of a process in clock ticks since boot, 0 if it is gone or a zombie. */
unsigned long long process_start(long pid)
{
	char path[64], line[1024];
	snprintf(path, sizeof path, "/proc/%ld/stat", pid);
	FILE *f = fopen(path, "r");
	if (!f)
		return 0;
	size_t n = fread(line, 1, sizeof line - 1, f);
	fclose(f);
	line[n] = '\0';
	char *p = strrchr(line, ')');
	if (!p || p[1] == '\0' || p[2] == 'Z' || p[2] == 'X')
		return 0;
	p += 2;                                /* at field 3, the state */
	for (int field = 3; field < 22 && p; field++) {
		p = strchr(p, ' ');
		if (p)
			p++;
	}
	return p ? strtoull(p, NULL, 10) : 0;
}

/* Looking costs microseconds (/proc), so a busy helper looks at most once a tick. */
void check_peer(struct helper *h)
{
	struct peer *p = &h->peer;
	long long now = now_ms();
	if (now - p->last_check < TICK_MS)
		return;
	p->last_check = now;
	if (p->known && !p->gone && !h->t->peer_alive(h)) {
		p->gone = true;
		p->gone_why = h->t->heartbeats ? "peer silent for over a second" : "peer helper died";
	}
}

static void take_hello(struct helper *h, const char *m, size_t len)
{
	char text[64];
	size_t n = len - HEADER < sizeof text - 1 ? len - HEADER : sizeof text - 1;
	memcpy(text, m + HEADER, n);
	text[n] = '\0';
	long pid = 0;
	unsigned long long start = 0;
	if (sscanf(text, "%ld %llu", &pid, &start) != 2 || pid <= 0)
		return;
	if (!h->t->hello_ok(h, pid, start))
		return; /* a hello left over from an earlier run, or from a second peer */
	h->peer.pid = pid;
	h->peer.start = start;
	h->peer.known = true;
	h->peer.gone = false;
	memcpy(h->peer.nonce, m + 1, 8);
	h->asm_.len = 0;
	h->asm_dropping = false;
	h->last_heard = now_ms();
}

static void take_chunk(struct helper *h, const char *m, size_t len, bool last)
{
	size_t n = len - HEADER;
	if (!h->asm_dropping && (h->asm_.len + n > (size_t)MAX_MESSAGE || !buf_reserve(&h->asm_, n))) {
		h->asm_.len = 0; /* cannot hold it: drop the message whole, up to its last chunk */
		h->asm_dropping = true;
	}
	if (h->asm_dropping) {
		h->asm_dropping = !last;
		return;
	}
	memcpy(h->asm_.data + h->asm_.len, m + HEADER, n);
	h->asm_.len += n;
	if (last) {
		struct buf t = h->hand;
		h->hand = h->asm_;
		h->asm_ = t;
		h->asm_.len = 0;
		h->hand_ready = true;
	}
}

/* One frame; anything not from the live peer (an earlier run's data) is dropped.  P
 * (a heartbeat) only says the peer lives. */
void take_incoming(struct helper *h, const char *m, size_t len)
{
	if (len < HEADER)
		return;
	char type = m[0];
	bool from_peer = h->peer.known && memcmp(m + 1, h->peer.nonce, 8) == 0;
	if (from_peer)
		h->last_heard = now_ms();
	if (type == 'H') {
		take_hello(h, m, len);
	} else if (type == 'B' && from_peer) {
		h->peer.gone = true;
		h->peer.gone_why = "peer shut down";
	} else if ((type == 'C' || type == 'D') && from_peer) {
		take_chunk(h, m, len, type == 'D');
	}
}

/* Take frames until one whole message is in hand or none is waiting. */
void drain_incoming(struct helper *h)
{
	while (!h->hand_ready) {
		ssize_t n = h->t->recv(h, h->frame, (size_t)h->in_size);
		if (n < 0) {
			if (errno == EINTR)
				continue;
			return; /* EAGAIN: empty */
		}
		take_incoming(h, h->frame, (size_t)n);
	}
}

/* The next frame to put on the queue (hello first, then the SEND's chunks): its length. */
static size_t next_frame(struct helper *h, bool *last)
{
	*last = false;
	if (h->hello_pending) {
		fill_header(h, 'H');
		unsigned long long start = h->have_proc ? process_start(getpid()) : 0;
		return HEADER + (size_t)snprintf(h->frame + HEADER, (size_t)h->out_size - HEADER,
						 "%ld %llu", (long)getpid(), start);
	}
	size_t room = (size_t)h->out_size - HEADER;
	size_t left = h->out_msg.len - h->out_off;
	size_t n = left < room ? left : room;
	*last = n == left;
	fill_header(h, *last ? 'D' : 'C');
	memcpy(h->frame + HEADER, h->out_msg.data + h->out_off, n);
	return HEADER + n;
}

/* A heartbeat when nothing else went out for a while (the zmq transport's). */
static void heartbeat(struct helper *h)
{
	if (!h->t->heartbeats || h->hello_pending || now_ms() - h->last_sent < HEARTBEAT_MS)
		return;
	fill_header(h, 'P');
	if (h->t->send(h, h->frame, HEADER) == 0)
		h->last_sent = now_ms();
}

/* Put as much of the hello and of the current SEND out as fits now. */
void pump_outgoing(struct helper *h)
{
	heartbeat(h);
	while (h->hello_pending || h->pending == SENDING) {
		if (!h->hello_pending && h->peer.gone) { /* nobody will ever take the rest */
			h->pending = IDLE;
			reply(h, "GONE %s", h->peer.gone_why);
			return;
		}
		bool last;
		size_t len = next_frame(h, &last);
		if (h->t->send(h, h->frame, len) < 0) {
			if (errno == EINTR)
				continue;
			if (errno == EAGAIN)
				return; /* full: wait for the peer to take one */
			if (h->hello_pending) {
				fprintf(stderr, "mqi: cannot send hello on %s: %s\n", h->out_name,
					strerror(errno));
				cleanup_and_exit(h, 1);
			}
			h->pending = IDLE;
			reply(h, "ERR cannot send on %s: %s", h->out_name, strerror(errno));
			return;
		}
		h->last_sent = now_ms();
		if (h->hello_pending) {
			h->hello_pending = false;
			continue;
		}
		h->out_off += len - HEADER;
		if (last) {
			h->pending = IDLE;
			reply(h, "OK");
		}
	}
}


/* Open the transport, pick a nonce and queue the hello; exits 1 saying why on failure. */
void frames_set_up(struct helper *h)
{
	FILE *r = fopen("/dev/urandom", "rb");
	if (!r || fread(h->nonce, 1, 8, r) != 8) {
		fprintf(stderr, "mqi: cannot pick a nonce: %s\n", strerror(errno));
		cleanup_and_exit(h, 1);
	}
	fclose(r);
	h->t->open(h);
	if (h->out_size <= HEADER + 32) {
		fprintf(stderr, "mqi: %s holds messages of only %ld bytes\n", h->out_name,
			h->out_size);
		cleanup_and_exit(h, 1);
	}
	h->frame = malloc((size_t)(h->in_size > h->out_size ? h->in_size : h->out_size));
	if (!h->frame) {
		fprintf(stderr, "mqi: cannot set up: %s\n", strerror(errno));
		cleanup_and_exit(h, 1);
	}
	h->have_proc = access("/proc/self/stat", R_OK) == 0;
	h->hello_pending = true;
	pump_outgoing(h);
}

/* Say bye (best effort: the peer may notice our end another way) and let the transport go. */
void frames_close(struct helper *h)
{
	if (h->frame && h->t) {
		fill_header(h, 'B');
		h->t->send(h, h->frame, HEADER);
	}
	if (h->t)
		h->t->close(h);
}
