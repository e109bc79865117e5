% Air3D in ToolboxLS, set up as specs/air3d.stl: 51 x 40 x 50 nodes on
% [-6, 20] x [-10, 10] x [0, 2 pi) (psi periodic), T = 2.8, WENO5 in space,
% third-order TVD RK in time, CFL 0.75, global Lax-Friedrichs. V stays below
% the obstacle far(x) = |(x, y)| - 5 with ToolboxLS's restricted update (the
% value can only fall), which is hjc's projection min(q, V) for G[0,2.8] far.
%
%   octave --no-gui -q --eval "addpath(genpath('TOOLBOXLS/Kernel')); addpath('bench/peers'); toolboxls_air3d('out.txt')"
%
% Prints the integration's wall time (tic/toc around odeCFL3 alone, without
% Octave's start-up or the grid's set-up) and its step count, and writes
% V(., 0) as text, one value per line in hjc's row-major order (x slowest),
% for a comparison of the answers.
function toolboxls_air3d(out_file)
  g.dim = 3;
  g.min = [-6; -10; 0];
  g.max = [20; 10; 2 * pi];
  g.N = [51; 40; 50];
  g.bdry = {@addGhostExtrapolate; @addGhostExtrapolate; @addGhostPeriodic};
  g.max(3) = g.max(3) * (1 - 1 / g.N(3));  % periodic: the last node is not 2 pi
  g = processGrid(g);

  far = sqrt(g.xs{1} .^ 2 + g.xs{2} .^ 2) - 5;

  inner.grid = g;
  inner.hamFunc = @hamiltonian;
  inner.partialFunc = @partials;
  inner.dissFunc = @artificialDissipationGLF;
  inner.derivFunc = @upwindFirstWENO5;
  inner.ve = 5;
  inner.vp = 5;
  scheme.innerFunc = @termLaxFriedrichs;
  scheme.innerData = inner;
  scheme.positive = 0;  % updates may only lower the value
  options = odeCFLset('factorCFL', 0.75, 'stats', 'on');

  tic;
  [t, y] = odeCFL3(@termRestrictUpdate, [0, 2.8], far(:), options, scheme);
  seconds = toc;
  printf('toolboxls air3d: %.3f s integrating to t = %g\n', seconds, t(end));
  write_values(out_file, reshape(y, g.shape), g);
end

% ToolboxLS solves phi_s + H(x, p) = 0 forward in s = T - t, so H is minus
% hjc's backward Hamiltonian max_w min_v p . f (the evader's turn rate w
% maximizes, the pursuer's v minimizes).
function h = hamiltonian(t, data, deriv, sd)
  g = sd.grid;
  drift = (-sd.ve + sd.vp * cos(g.xs{3})) .* deriv{1} + sd.vp * sin(g.xs{3}) .* deriv{2};
  h = -(drift + abs(g.xs{2} .* deriv{1} - g.xs{1} .* deriv{2} - deriv{3}) - abs(deriv{3}));
end

% |dH/dp_i| bounds for the Lax-Friedrichs dissipation, per axis.
function alpha = partials(t, data, derivMin, derivMax, sd, dim)
  g = sd.grid;
  switch dim
    case 1
      alpha = abs(-sd.ve + sd.vp * cos(g.xs{3})) + abs(g.xs{2});
    case 2
      alpha = abs(sd.vp * sin(g.xs{3})) + abs(g.xs{1});
    otherwise
      alpha = 2;
  end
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
