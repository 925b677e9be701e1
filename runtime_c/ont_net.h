/* ont_net: the merged controller network as flat arrays, and its interpreter.
 *
 * Nodes are numbered 0..nnode-1: the ninput inputs first, then every other node in
 * evaluation (topological) order. Node k >= ninput sums its incoming links
 * [first_link[k-ninput], first_link[k-ninput+1]) in array order and applies the steepened
 * sigmoid of Eq. 2.1; a node with no active link is sigmoid(0) = 0.5, as in neat-python.
 * Every link belongs to one module (0..31); a link is active when its module's bit is set
 * in the mask, so switching a module off equals removing its links (thesis 3.3.2).
 *
 * The arrays are the caller's; nothing here allocates. The Python twin of ont_net_eval is
 * ontogeny.network.evaluate, and the generated C must agree with both to the last bit.
 */
#ifndef ONT_NET_H
#define ONT_NET_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ONT_MAX_MODULES 32

typedef struct ont_net_ {
  int ninput;             /* input nodes, numbered 0..ninput-1 */
  int noutput;            /* output nodes */
  int nnode;              /* all nodes */
  int nlink;              /* all links */
  const int* first_link;  /* (nnode-ninput+1): links of node ninput+i start at first_link[i] */
  const int* link_src;    /* (nlink) source node of each link, < its destination in order */
  const double* link_w;   /* (nlink) weight */
  const int* link_module; /* (nlink) module 0..ONT_MAX_MODULES-1 */
  const int* output_node; /* (noutput) node index of each output, in output order */
} ont_net;

/* Why a network was refused by ont_net_check. */
typedef enum ont_net_error_ {
  ONT_NET_OK = 0,
  ONT_NET_BAD_SIZE,        /* negative or inconsistent counts, null arrays */
  ONT_NET_BAD_LINK_RANGE,  /* first_link not increasing from 0 to nlink */
  ONT_NET_BAD_SOURCE,      /* a link source out of range or not earlier: a cycle or bad index */
  ONT_NET_BAD_WEIGHT,      /* a weight that is NaN or infinite */
  ONT_NET_BAD_MODULE,      /* a module index outside 0..ONT_MAX_MODULES-1 */
  ONT_NET_BAD_OUTPUT       /* an output index that is an input, out of range, or repeated */
} ont_net_error;

/* Eq. 2.1, 1/(1+exp(-4.924273 x)); the argument is clamped to +-60 after scaling so that exp
 * never overflows (neat-python clamps the same way). */
#define ONT_SIGMOID_SLOPE 4.924273
double ont_sigmoid(double x);

/* Validate a network; return ONT_NET_OK or the first problem, with the offending index in
 * *where (may be NULL). */
ont_net_error ont_net_check(const ont_net* net, int* where);
const char* ont_net_error_str(ont_net_error e);

/* Evaluate: in (ninput) -> out (noutput) in [0,1], with module mask bits; value (nnode) is the
 * caller's scratch. Assumes ont_net_check passed. */
void ont_net_eval(const ont_net* net, uint32_t mask, const double* in, double* value, double* out);

#ifdef __cplusplus
}
#endif
#endif /* ONT_NET_H */
