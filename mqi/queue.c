/*
 * queue.c: the POSIX queue transport, mqI's default: one queue each way, created
 * exclusively and checked to be ours (PROTOCOL.md, "Whose queues"); the peer's death
 * is noticed by watching its pid.
 */
#include "helper.h"

/* The per-user limit on queue memory, said so that a user can act on it (EMFILE). */
static void limit_hint(char *out, size_t size)
{
	struct rlimit rl;
	long soft = getrlimit(RLIMIT_MSGQUEUE, &rl) == 0 ? (long)rl.rlim_cur : -1;
	int held = -1;
	DIR *d = opendir("/dev/mqueue");
	if (d) {
		struct dirent *e;
		struct stat st;
		held = 0;
		while ((e = readdir(d)))
			if (e->d_name[0] != '.' && fstatat(dirfd(d), e->d_name, &st, 0) == 0 &&
			    st.st_uid == geteuid())
				held++;
		closedir(d);
	}
	char holds[64];
	if (held >= 0)
		snprintf(holds, sizeof holds, "this user holds %d queues in /dev/mqueue", held);
	else
		snprintf(holds, sizeof holds, "mount /dev/mqueue to count this user's queues");
	snprintf(out, size,
		 "the per-user limit on queue memory RLIMIT_MSGQUEUE (%ld bytes) is used up: %s; "
		 "`snarpy clean` removes those crashed runs left, and `ulimit -q BYTES` raises the "
		 "limit (up to its hard limit)", soft, holds);
}

static _Noreturn void cannot_open(struct helper *h, const char *name, int e)
{
	char why[400];
	if (e == EMFILE)
		limit_hint(why, sizeof why);
	else
		snprintf(why, sizeof why, "%s%s", strerror(e),
			 e == ENOSPC ? " (the system-wide queue count fs.mqueue.queues_max is reached)"
				     : "");
	fprintf(stderr, "mqi: cannot create queue %s: %s\n", name, why);
	reply(h, "ERR cannot create queue %s: %s", name, why);
	cleanup_and_exit(h, 1);
}

static _Noreturn void refuse(struct helper *h, const char *name, const char *why)
{
	const char *what = "already exists and is not this run's";
	const char *then = "refused without reading, writing or removing it (someone may be "
			   "trying to listen in or to drive the robot): use other queue numbers";
	fprintf(stderr, "mqi: queue %s %s: %s; %s\n", name, what, why, then);
	reply(h, "ERR queue %s %s: %s; %s", name, what, why, then);
	cleanup_and_exit(h, 1);
}

/* Why the queue open on q is not this user's private queue, or NULL if it is. */
static const char *not_ours(mqd_t q, char *why, size_t size)
{
	struct stat st;
	if (fstat((int)q, &st) < 0)
		snprintf(why, size, "cannot look at it: %s", strerror(errno));
	else if (st.st_uid != geteuid())
		snprintf(why, size, "it belongs to uid %ld, not to this user (uid %ld)",
			 (long)st.st_uid, (long)geteuid());
	else if (st.st_mode & 077)
		snprintf(why, size, "its mode is %04o, not 0600", (unsigned)(st.st_mode & 0777));
	else
		return NULL;
	return why;
}

static mqd_t create_queue(const char *name, int flags)
{
	struct mq_attr attr = {.mq_maxmsg = WANT_MAXMSG, .mq_msgsize = WANT_MSGSIZE};
	int how = flags | O_CREAT | O_EXCL | O_NONBLOCK;
	mqd_t q = mq_open(name, how, 0600, &attr);
	if (q == (mqd_t)-1 && errno == EINVAL) /* a system with lower ceilings */
		q = mq_open(name, how, 0600, NULL);
	return q;
}

/* Create the queue exclusively or, if it exists, open it when it is ours (PROTOCOL.md,
 * "Whose queues"); exits 1 saying why otherwise, leaving someone else's queue alone. */
static mqd_t open_queue(struct helper *h, const char *name, int flags)
{
	for (int tries = 0; tries < 5; tries++) { /* the peer may unlink between two tries */
		mqd_t q = create_queue(name, flags);
		if (q != (mqd_t)-1)
			return q;
		if (errno != EEXIST)
			cannot_open(h, name, errno);
		q = mq_open(name, flags | O_NONBLOCK);
		if (q == (mqd_t)-1 && errno == ENOENT)
			continue;
		if (q == (mqd_t)-1 && errno == EACCES)
			refuse(h, name, "this user may not even open it");
		if (q == (mqd_t)-1)
			cannot_open(h, name, errno);
		char why[128];
		if (!not_ours(q, why, sizeof why))
			return q;
		mq_close(q);
		refuse(h, name, why);
	}
	cannot_open(h, name, EEXIST);
}

/* Unlink name only if it still is the queue held on q, not one made since by another. */
static void unlink_held(const char *name, mqd_t q)
{
	struct stat held, now;
	if (q == (mqd_t)-1 || fstat((int)q, &held) < 0)
		return;
	mqd_t again = mq_open(name, O_RDONLY | O_NONBLOCK);
	if (again == (mqd_t)-1)
		return;
	bool same = fstat((int)again, &now) == 0 && now.st_ino == held.st_ino &&
		    now.st_dev == held.st_dev;
	mq_close(again);
	if (same)
		mq_unlink(name);
}

static bool alive(const struct helper *h, long pid, unsigned long long start)
{
	if (h->have_proc)
		return process_start(pid) == start;
	return kill((pid_t)pid, 0) == 0 || errno == EPERM;
}

static bool queue_peer_alive(struct helper *h)
{
	return alive(h, h->peer.pid, h->peer.start);
}

static bool queue_hello_ok(struct helper *h, long pid, unsigned long long start)
{
	return alive(h, pid, start);
}

/* The queue held on q opened a second time, to block on; -1 if that is not the same queue. */
static mqd_t open_blocking(const char *name, mqd_t q)
{
	struct stat held, again;
	mqd_t b = mq_open(name, O_RDONLY);
	if (b == (mqd_t)-1)
		return b;
	if (fstat((int)q, &held) == 0 && fstat((int)b, &again) == 0 &&
	    held.st_ino == again.st_ino && held.st_dev == again.st_dev)
		return b;
	mq_close(b);
	return (mqd_t)-1;
}

static void queue_open(struct helper *h)
{
	umask(077);
	h->in = open_queue(h, h->in_name, O_RDONLY);
	h->in_wait = open_blocking(h->in_name, h->in);
	h->out = open_queue(h, h->out_name, O_WRONLY);
	struct mq_attr in_attr, out_attr;
	mq_getattr(h->in, &in_attr);
	mq_getattr(h->out, &out_attr);
	h->in_size = in_attr.mq_msgsize;
	h->out_size = out_attr.mq_msgsize;
}

static ssize_t queue_recv(struct helper *h, char *buf, size_t cap)
{
	return mq_receive(h->in, buf, cap, NULL);
}

static int queue_send(struct helper *h, const char *buf, size_t len)
{
	return h->out == (mqd_t)-1 ? -1 : mq_send(h->out, buf, len, 0);
}

static ssize_t queue_recv_wait(struct helper *h, char *buf, size_t cap, int timeout_ms)
{
	if (timeout_ms == 0 || h->in_wait == (mqd_t)-1) {
		/* no second descriptor (it was not the same queue): poll, then take, as before */
		struct pollfd in = {.fd = (int)h->in, .events = POLLIN};
		if (timeout_ms > 0 && poll(&in, 1, timeout_ms) == 0) {
			errno = ETIMEDOUT;
			return -1;
		}
		ssize_t n = mq_receive(h->in, buf, cap, NULL);
		if (n < 0 && errno == EAGAIN)
			errno = ETIMEDOUT;
		return n;
	}
	struct timespec until;
	clock_gettime(CLOCK_REALTIME, &until);
	until.tv_sec += timeout_ms / 1000;
	until.tv_nsec += (long)(timeout_ms % 1000) * 1000000L;
	if (until.tv_nsec >= 1000000000L) {
		until.tv_sec++;
		until.tv_nsec -= 1000000000L;
	}
	return mq_timedreceive(h->in_wait, buf, cap, NULL, &until);
}

static int queue_wait(struct helper *h, bool in, bool out, int timeout_ms, bool ready[3])
{
	struct pollfd fds[3] = {
		{.fd = STDIN_FILENO, .events = h->stdin_eof ? 0 : POLLIN},
		{.fd = in ? (int)h->in : -1, .events = POLLIN},
		{.fd = out ? (int)h->out : -1, .events = POLLOUT},
	};
	int n = poll(fds, 3, timeout_ms);
	for (int i = 0; i < 3; i++)
		ready[i] = n > 0 && (fds[i].revents & (POLLIN | POLLOUT | POLLHUP | POLLERR));
	return n;
}

static void queue_close(struct helper *h)
{
	unlink_held(h->out_name, h->out);
	unlink_held(h->in_name, h->in);
}

const struct transport queue_transport = {
	.open = queue_open,
	.recv = queue_recv,
	.send = queue_send,
	.wait = queue_wait,
	.recv_wait = queue_recv_wait,
	.peer_alive = queue_peer_alive,
	.hello_ok = queue_hello_ok,
	.close = queue_close,
	.heartbeats = false,
};
