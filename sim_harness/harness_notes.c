/* harness_notes.c: the report's notes (harness_notes.h). */
#include "harness_notes.h"

#include <stdio.h>
#include <stdlib.h>

/* notes[n++] = a 400-byte copy of FMT with A and B, while there is room */
void hs_add_note(char* notes[], int* n, const char* fmt, const char* a, const char* b) {
  if (*n >= HS_MAX_NOTES) return;
  char* text = (char*)malloc(400);
  if (!text) return;
  snprintf(text, 400, fmt, a, b);
  notes[(*n)++] = text;
}
