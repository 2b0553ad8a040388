/**
 * Lesson 10: wide BVHs. The binary tree on screen collapsed to 4 and 8 children per node (src/core/wide.ts, the
 * idea of the WASM core's four-wide walk): levels, nodes, bytes, box tests and node fetches per ray, measured on
 * the same rays; and why hardware walks wide nodes.
 */
import type { Lesson } from '../types';
import { rangeChoices, ratio } from './helpers';

export const wideBvh: Lesson = {
  id: 'wide-bvh',
  title: '10. Wide BVHs: four and eight children',
  summary: 'Collapse the binary tree to 4 and 8 children: fewer levels and fetches, more boxes per node, measured.',
  base: { scene: 'bunny', mode: 'build', strategy: 'sah-binned', leafSize: 4, depth: [0, 5] },
  steps: [
    {
      title: 'Collapse to four',
      measure: ['wide'],
      panel: 'bars',
      bars: ['binaryLevels', 'wide4Levels', 'wide8Levels'],
      narration: [
        'The binary tree on screen: {binaryInner} inner nodes, {binaryLevels} levels down to its deepest leaf.',
        "To collapse it, each wide node starts from a binary node's two children and keeps opening the inner child with the largest surface area until it holds four children (or only leaves).",
      ],
      question: {
        prompt: 'With up to four children per node, how deep is the deepest leaf?',
        hidesPanel: true,
        choices: rangeChoices(
          (f) => ratio(f.wide4Levels, f.binaryLevels),
          [0.35, 0.8],
          { above: 'about as deep ({binaryLevels})', between: 'about half as deep', below: 'a quarter as deep' },
          true,
        ),
        reveal: ['{wide4Levels} levels with four children, {wide8Levels} with eight, against {binaryLevels}.'],
        why: 'Each wide node swallows two binary levels (four children) or three (eight), where the tree is full.',
      },
    },
    {
      title: 'Nodes and bytes',
      measure: ['wide'],
      panel: 'bars',
      bars: ['binaryBytes', 'wide4Bytes', 'wide8Bytes'],
      narration: [
        'Binary: {binaryInner} inner nodes, {binaryBytes} bytes of nodes. Four-wide: {wide4Nodes} nodes of 4 child slots (32 bytes a slot), {wide4Bytes} bytes. Eight-wide: {wide8Nodes} nodes, {wide8Bytes} bytes.',
        'Not every slot is used: {wide4Fill|pct} of the four-wide slots and {wide8Fill|pct} of the eight-wide ones hold a child, because a subtree that ends in leaves cannot be opened further. Hardware layouts win the bytes back by storing the child boxes quantized, in a few bits relative to the parent.',
      ],
    },
    {
      title: 'Box tests and fetches per ray',
      measure: ['wide'],
      panel: 'bars',
      bars: ['binaryFetches', 'wide4Fetches', 'wide8Fetches'],
      narration: [
        'The same {wideRays} rays go through all three trees, with the same answers (the tests check them against brute force).',
      ],
      question: {
        prompt: 'Per ray, does the four-wide tree test more boxes than the binary tree, or fewer?',
        hidesPanel: true,
        choices: rangeChoices(
          (f) => ratio(f.wide4BoxTests, f.binaryBoxTests),
          [0.9, 1.1],
          { above: 'more', between: 'about the same (within 10%)', below: 'fewer' },
          true,
        ),
        reveal: [
          'Box tests per ray: {binaryBoxTests|f1} binary, {wide4BoxTests|f1} four-wide, {wide8BoxTests|f1} eight-wide.',
          'Nodes fetched per ray: {binaryFetches|f1} binary, {wide4Fetches|f1} four-wide, {wide8Fetches|f1} eight-wide.',
        ],
        why: 'A wide node tests all its children, also those a binary walk would have pruned one level up; but it is one fetch from memory instead of several.',
      },
    },
    {
      title: 'Why hardware walks wide nodes',
      measure: ['wide'],
      panel: 'bars',
      bars: ['binaryFetches', 'wide4Fetches', 'wide8Fetches'],
      narration: [
        'A box test is a few multiplies; waiting for a node to arrive from memory costs far more. An eight-wide node is one fetch of {wide8Bytes} / {wide8Nodes} bytes whose eight boxes a SIMD unit (or a ray-tracing core) tests at once.',
        'Here a ray fetches {wide8Fetches|f1} nodes in the eight-wide tree instead of {binaryFetches|f1}, and a GPU keeps less state per ray: a shorter stack for a tree {wide8Levels} levels deep instead of {binaryLevels}. That is why RTX and RDNA hardware traverse wide BVHs.',
      ],
    },
  ],
};
