#include "ont_net.h"

#include <math.h>
#include <stddef.h>

double ont_sigmoid(double x) {
  double z = ONT_SIGMOID_SLOPE * x;
  z = z > 60.0 ? 60.0 : (z < -60.0 ? -60.0 : z);
  return 1.0 / (1.0 + exp(-z));
}

const char* ont_net_error_str(ont_net_error e) {
  switch (e) {
    case ONT_NET_OK: return "ok";
    case ONT_NET_BAD_SIZE: return "inconsistent sizes or missing arrays";
    case ONT_NET_BAD_LINK_RANGE: return "first_link is not a non-decreasing range from 0 to nlink";
    case ONT_NET_BAD_SOURCE: return "a link's source is out of range or not before its node (cycle or bad index)";
    case ONT_NET_BAD_WEIGHT: return "a link weight is not finite";
    case ONT_NET_BAD_MODULE: return "a link's module is outside 0..31";
    case ONT_NET_BAD_OUTPUT: return "an output index is an input, out of range, or repeated";
  }
  return "unknown error";
}

static ont_net_error fail(ont_net_error e, int index, int* where) {
  if (where) *where = index;
  return e;
}

ont_net_error ont_net_check(const ont_net* net, int* where) {
  if (where) *where = -1;
  if (!net || net->ninput < 0 || net->noutput < 0 || net->nlink < 0 ||
      net->nnode < net->ninput + net->noutput || !net->first_link || !net->output_node ||
      (net->nlink > 0 && (!net->link_src || !net->link_w || !net->link_module)))
    return ONT_NET_BAD_SIZE;
  int neval = net->nnode - net->ninput;
  if (net->first_link[0] != 0 || net->first_link[neval] != net->nlink)
    return fail(ONT_NET_BAD_LINK_RANGE, 0, where);
  for (int i = 0; i < neval; i++) {
    int a = net->first_link[i], b = net->first_link[i + 1];
    if (b < a) return fail(ONT_NET_BAD_LINK_RANGE, i, where);
    for (int l = a; l < b; l++) {
      /* sources come earlier in the order: a feed-forward network with no cycle */
      if (net->link_src[l] < 0 || net->link_src[l] >= net->ninput + i)
        return fail(ONT_NET_BAD_SOURCE, l, where);
      if (!isfinite(net->link_w[l])) return fail(ONT_NET_BAD_WEIGHT, l, where);
      if (net->link_module[l] < 0 || net->link_module[l] >= ONT_MAX_MODULES)
        return fail(ONT_NET_BAD_MODULE, l, where);
    }
  }
  for (int o = 0; o < net->noutput; o++) {
    int k = net->output_node[o];
    if (k < net->ninput || k >= net->nnode) return fail(ONT_NET_BAD_OUTPUT, o, where);
    for (int p = 0; p < o; p++)
      if (net->output_node[p] == k) return fail(ONT_NET_BAD_OUTPUT, o, where);
  }
  return ONT_NET_OK;
}

void ont_net_eval(const ont_net* net, uint32_t mask, const double* in, double* value, double* out) {
  for (int k = 0; k < net->ninput; k++) value[k] = in[k];
  int neval = net->nnode - net->ninput;
  for (int i = 0; i < neval; i++) {
    double sum = 0.0;
    for (int l = net->first_link[i]; l < net->first_link[i + 1]; l++)
      if (mask >> net->link_module[l] & 1u) sum += value[net->link_src[l]] * net->link_w[l];
    value[net->ninput + i] = ont_sigmoid(sum);
  }
  for (int o = 0; o < net->noutput; o++) out[o] = value[net->output_node[o]];
}
