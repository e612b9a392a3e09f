/** How closely a computation must match a committed test vector: contracts/tolerances.json (pytest reads it too). */
import json from '../../contracts/tolerances.json';

export const TOLERANCES = json.vectors;
