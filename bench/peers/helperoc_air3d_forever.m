% Air3D's collision avoidance forever in helperOC, set up as
% specs/air3d_forever.stl (G[0, inf) far): 51 x 40 x 50 nodes on
% [-6, 20] x [-10, 10] x [0, 2 pi) (psi periodic), helperOC's Air3D class
% (ve = vp = 5, both turn rates in [-1, 1]), solved by HJIPDE_solve with
% minWith 'zero' (ToolboxLS's restricted update: the value can only fall,
% hjc's projection min(q, V)) until extraArgs.stopConverge stops it.
% helperOC picks the scheme itself: accuracy 'veryHigh' is WENO5
% (upwindFirstWENO5) with TVD RK3 (odeCFL3) and global Lax-Friedrichs; its
% CFL factor is fixed at 0.8 inside HJIPDE_solve (hjc's spec has 0.75).
%
%   octave --no-gui -q --eval "addpath(genpath('TOOLBOXLS/Kernel')); addpath(genpath('HELPEROC')); addpath('bench/peers'); helperoc_air3d_forever('out.txt')"
%
% Arguments (all optional after out_file): threshold (helperOC's
% convergeThreshold, default 1e-4), dt (the output spacing, default 0.1),
% ignore_boundary (helperOC's ignoreBoundary, default true), t_max (the last
% output time, default 20).
%
% helperOC's criterion: at each output time, the largest |V(tau_i) -
% V(tau_i-1)| over the grid (with ignoreBoundary, over the nodes more than
% 4 cells from every edge, psi's included) is below the threshold. Besides
% the time at which it stopped, this prints for every output time that
% change, the same over the whole grid and over hjc's band |V| <= 1, and how
% many nodes changed sign; and writes the last V as text, one value per
% line in hjc's row-major order (x slowest).
function helperoc_air3d_forever(out_file, threshold, dt, ignore_boundary, t_max)
  if nargin < 2 || isempty(threshold), threshold = 1e-4; end
  if nargin < 3 || isempty(dt), dt = 0.1; end
  if nargin < 4 || isempty(ignore_boundary), ignore_boundary = true; end
  if nargin < 5 || isempty(t_max), t_max = 20; end

  g = createGrid([-6; -10; 0], [20; 10; 2 * pi], [51; 40; 50], 3);
  far = sqrt(g.xs{1} .^ 2 + g.xs{2} .^ 2) - 5;  % < 0 in the collision set

  scheme.grid = g;
  scheme.dynSys = Air3D(zeros(3, 1), 1, 1, 5, 5);
  scheme.accuracy = 'veryHigh';
  scheme.uMode = 'max';  % the evader's turn rate keeps V high (avoid)
  scheme.dMode = 'min';  % the pursuer's lowers it
  extra.stopConverge = true;
  extra.convergeThreshold = threshold;
  extra.ignoreBoundary = ignore_boundary;
  extra.quiet = true;
  tau = 0:dt:t_max;

  tic;
  [data, tau_out, outs] = HJIPDE_solve(far, tau, scheme, 'zero', extra);
  seconds = toc;
  n = numel(tau_out);
  if isfield(outs, 'stoptau')
    printf('helperoc air3d_forever: converged at t = %g (threshold %g, spacing %g, ignoreBoundary %d), %.3f s\n', ...
           outs.stoptau, threshold, dt, ignore_boundary, seconds);
  else
    printf('helperoc air3d_forever: not converged by t = %g (threshold %g, spacing %g, ignoreBoundary %d), %.3f s\n', ...
           tau_out(end), threshold, dt, ignore_boundary, seconds);
  end

  inner = true(g.shape);  % the nodes helperOC's ignoreBoundary keeps
  for d = 1:3
    keep = g.vs{d} > g.min(d) + 4 * g.dx(d) & g.vs{d} < g.max(d) - 4 * g.dx(d);
    sz = ones(1, 3);
    sz(d) = numel(keep);
    inner = inner & repmat(reshape(keep, sz), g.shape ./ sz);
  end
  printf('%8s %12s %12s %12s %8s\n', 't', 'dV inner', 'dV all', 'dV |V|<=1', 'flips');
  for i = 2:n
    a = data(:, :, :, i - 1);
    b = data(:, :, :, i);
    d = abs(b - a);
    band = abs(b) <= 1;
    printf('%8.3f %12.3g %12.3g %12.3g %8d\n', tau_out(i), max(d(inner)), max(d(:)), ...
           max(d(band)), nnz(sign(a) ~= sign(b)));
  end
  write_values(out_file, data(:, :, :, n), g);
end

% V in hjc's order: row-major with axis 1 slowest; Octave arrays are
% column-major (axis 1 fastest), so the axes are reversed before flattening.
function write_values(file, v, g)
  if isempty(file)
    return;
  end
  w = permute(v, g.dim:-1:1);
  f = fopen(file, 'w');
  fprintf(f, '%.17g\n', w(:));
  fclose(f);
end
