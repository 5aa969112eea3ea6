/* Is any lane of a comparison's mask set? PoCL's any() tests lane after lane, a branch each; an OR of halves
 * ends in one test. */
#ifndef CLSHADE_MASKS_H
#define CLSHADE_MASKS_H

#define OR_HALVES(mask) ((mask).lo | (mask).hi)
#define ANY4(mask) (OR_HALVES(OR_HALVES(mask)) < 0)
#define ANY8(mask) (OR_HALVES(OR_HALVES(OR_HALVES(mask))) < 0)

#endif
