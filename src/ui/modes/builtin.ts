/**
 * The page's modes, registered in switch order by importing them (see registry.ts for the extension point).
 * A new mode adds its import line here, or is imported by whatever loads it (an effect's loader).
 */
import './ray-mode';
import './build-mode';
import './heatmap-mode';
import '../compare/register';
import './motion-mode';
import './query-mode';
import './instances-mode';
