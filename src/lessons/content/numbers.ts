/** Lesson 7: the article's numbers, measured on the mesh on screen: nodes, bytes, depth, SAH vs median speed. */
import type { Lesson } from '../types';

const SLOW = 1.4;

export const numbers: Lesson = {
  id: 'numbers',
  title: '7. The numbers',
  summary: 'Nodes vs 2n - 1, bytes per node, depth vs log2 n, SAH vs median speed, measured here.',
  base: { scene: 'bunny', mode: 'build', strategy: 'sah-sweep', depth: [0, 5] },
  steps: [
    {
      title: 'How many nodes?',
      panel: 'bars',
      bars: ['leaves', 'nodes', 'twoLeavesMinusOne'],
      narration: ['The tree on screen was built over the bunny with leaves of up to {leafSize} triangles.'],
      question: {
        prompt: 'The tree has {leaves} leaves. How many nodes in all?',
        choices: [
          { label: '{leaves}', correct: (f) => f.nodes === f.leaves },
          { label: '{twoLeavesMinusOne}', correct: (f) => f.nodes === f.twoLeavesMinusOne },
          { label: '{triangles}', correct: (f) => f.nodes === f.triangles },
        ],
        reveal: [
          'This tree: {leaves} leaves, {inner} inner nodes, {nodes} nodes; 2 x {leaves} - 1 = {twoLeavesMinusOne}.',
          'With one triangle per leaf it would be 2n - 1 = {twoTrianglesMinusOne}; leaves of up to {leafSize} triangles make it smaller.',
        ],
        why: 'Every inner node has exactly two children, so each split adds one leaf and one inner node: one inner node fewer than leaves.',
        hidesPanel: true,
      },
    },
    {
      title: 'Bytes per node',
      narration: [
        'The node buffer of this tree is {nodeBytes} bytes for {nodes} nodes: {bytesPerNode} bytes a node (six floats for the box, one index, one count).',
        'With the same shape, a 10-million-triangle mesh would need about {mbFor10M|int} MB of nodes: memory is a real limit, which is why wide and compressed trees exist.',
      ],
    },
    {
      title: 'Depth vs log2 n',
      panel: 'bars',
      bars: ['log2Leaves', 'meanLeafDepth', 'maxDepth'],
      narration: [
        'A perfectly balanced tree over {leaves} leaves would be log2 {leaves} = {log2Leaves|f1} levels deep.',
        'This SAH tree: mean leaf depth {meanLeafDepth|f1}, deepest leaf {maxDepth}. SAH trades balance for cheaper boxes, so some branches run deeper.',
      ],
    },
    {
      title: 'SAH vs median, traced here',
      panel: 'bars',
      bars: ['medianMrays', 'sahMrays', 'wasmMedianMrays', 'wasmSahMrays'],
      measure: ['speed'],
      narration: [
        'The same {speedRays} rays went through an SAH tree and a median tree of this mesh, {speedRounds} rounds side by side in this browser, in both engines of this page. The article says SAH traces 1.5 to 2x faster.',
        'TypeScript core (the one that records every step): SAH {sahMrays|f2} million rays/s, median {medianMrays|f2}: {speedRatio|f2}x (rounds from {speedRatioLo|f2}x to {speedRatioHi|f2}x).',
        'WASM engine (the one that traces the page’s rays at scale): SAH {wasmSahMrays|f2} million rays/s, median {wasmMedianMrays|f2}: {wasmSpeedRatio|f2}x (rounds from {wasmSpeedRatioLo|f2}x to {wasmSpeedRatioHi|f2}x). Its answers were checked against the TS core’s, ray by ray.',
        {
          text: 'Warning: the WASM engine gave a different closest hit for {wasmMismatches} rays, so its speed is not shown.',
          when: (f) => (f.wasmMismatches ?? 0) > 0,
        },
        {
          text: 'Here the gain is smaller than the article’s. Counted in tests, not time: {sahTestsPerRay|f1} per ray with SAH, {medianTestsPerRay|f1} with the median ({testsRatio|f2}x). A compact scanned mesh has little empty space for SAH to cut away, so a median split is already decent; timings on a shared machine are noisy too.',
          when: (f) => (f.speedRatio ?? 0) < SLOW && (f.wasmSpeedRatio ?? 0) < SLOW,
        },
        {
          text: 'That is in line with the claim: in tests, {sahTestsPerRay|f1} per ray against {medianTestsPerRay|f1}.',
          when: (f) => (f.speedRatio ?? 0) >= SLOW && (f.wasmSpeedRatio ?? SLOW) >= SLOW,
        },
        {
          text: 'The two engines disagree about the gain: the trees and rays are the same ({testsRatio|f2}x fewer tests per ray with SAH), but each engine pays its own price per box and per triangle test, so the same saving in tests buys a different saving in time.',
          when: (f) =>
            f.wasmSpeedRatio !== undefined &&
            f.speedRatio !== undefined &&
            f.speedRatio >= SLOW !== f.wasmSpeedRatio >= SLOW,
        },
      ],
    },
    {
      title: 'Where SAH pays',
      state: { scene: 'cluster-outlier' },
      panel: 'bars',
      bars: ['medianMrays', 'sahMrays', 'wasmMedianMrays', 'wasmSahMrays'],
      measure: ['speed'],
      narration: [
        'A cluster with one outlier: the median split drags the empty gap down the tree, SAH cuts it off at once.',
        'TypeScript core: SAH {sahMrays|f2} million rays/s, median {medianMrays|f2}: {speedRatio|f2}x. In tests per ray: {sahTestsPerRay|f1} against {medianTestsPerRay|f1} ({testsRatio|f2}x).',
        'WASM engine: SAH {wasmSahMrays|f2} million rays/s, median {wasmMedianMrays|f2}: {wasmSpeedRatio|f2}x.',
      ],
    },
  ],
};
