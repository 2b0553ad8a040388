/** Placeholder replaced by the embed frame. */
export function startEmbed(_: unknown): void {}
