// The markdown table of a comparison's JSON export (the page's "Export JSON" or `bvhlab compare --json`), as
// docs/compare.md shows it: the same table `bvhlab compare` prints.
//   npx tsx scripts/compare-table.ts EXPORT.json
import { readFileSync } from 'node:fs';
import { comparisonTable } from '../src/cli/compare';
import type { MeasureResult } from '../src/core/measure/index';

const file = process.argv[2];
if (!file) {
  console.error('usage: npx tsx scripts/compare-table.ts EXPORT.json');
  process.exit(2);
}
const data = JSON.parse(readFileSync(file, 'utf8')) as Pick<MeasureResult, 'rows'>;
console.log(comparisonTable(data as MeasureResult));
