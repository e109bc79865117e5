% The drone of specs/drone.stl in ToolboxLS, as hjc plans it: one GRA
% stage, (in_range U[0,10] pad) | G[0,10] in_range, on 201 x 201 nodes on
% [-12, 12]^2, WENO5 in space, third-order TVD RK in time, CFL 0.8 (the
% comparison's settings: `hjc compile specs/drone.stl --nodes 201 --cfl 0.8`),
% global Lax-Friedrichs. Dynamics px' = u0 + d0, py' = u1 + d1 with the
% control u in the unit ball (maximizing) and the disturbance d in the box
% [-1.1, 2]^2 (minimizing). r = sdf(pad), q = l = in_range = 9 - |(px, py)|;
% V(., 10) = min(q, max(r, l)) and after every step V <- min(q, max(r, V)).
%
%   octave --no-gui -q --eval "addpath(genpath('TOOLBOXLS/Kernel')); addpath('bench/peers'); toolboxls_drone('out.txt')"
%
% Prints the integration's wall time (tic/toc around odeCFL3 alone) and
% writes V(., 0) as text, one value per line in hjc's row-major order.
function toolboxls_drone(out_file)
  g.dim = 2;
  g.min = [-12; -12];
  g.max = [12; 12];
  g.N = [201; 201];
  g.bdry = @addGhostExtrapolate;
  g = processGrid(g);

  r = pad_distance(g.xs{1}, g.xs{2});
  q = 9 - sqrt(g.xs{1} .^ 2 + g.xs{2} .^ 2);
  v = min(q, max(r, q));

  sd.grid = g;
  sd.hamFunc = @hamiltonian;
  sd.partialFunc = @partials;
  sd.dissFunc = @artificialDissipationGLF;
  sd.derivFunc = @upwindFirstWENO5;
  sd.dlo = [-1.1; -1.1];
  sd.dhi = [2; 2];
  sd.r = r(:);
  sd.q = q(:);
  options = odeCFLset('factorCFL', 0.8, 'stats', 'on', 'postTimestep', @project);

  tic;
  [t, y] = odeCFL3(@termLaxFriedrichs, [0, 10], v(:), options, sd);
  seconds = toc;
  printf('toolboxls drone: %.3f s integrating to t = %g\n', seconds, t(end));
  if ~isempty(out_file)
    w = permute(reshape(y, g.shape), [2, 1]);
    f = fopen(out_file, 'w');
    fprintf(f, '%.17g\n', w(:));
    fclose(f);
  end
end

% The GRA projection after each step.
function [y, sd] = project(t, y, sd)
  y = min(sd.q, max(sd.r, y));
end

% Forward in s = 10 - t: H = -(max_u min_d p . (u + d))
%                          = -(|p| + sum_i min(p_i dlo_i, p_i dhi_i)).
function h = hamiltonian(t, data, deriv, sd)
  h = -(sqrt(deriv{1} .^ 2 + deriv{2} .^ 2) ...
        + min(deriv{1} * sd.dlo(1), deriv{1} * sd.dhi(1)) ...
        + min(deriv{2} * sd.dlo(2), deriv{2} * sd.dhi(2)));
end

% |dH/dp_i| <= max |u_i| + max |d_i| = 1 + 2 on both axes.
function alpha = partials(t, data, derivMin, derivMax, sd, dim)
  alpha = 1 + max(abs(sd.dlo(dim)), abs(sd.dhi(dim)));
end

% The signed distance to the L-shaped pad (> 0 inside): the union of the
% boxes [-1, 6] x [5, 6] and [5, 6] x [-1, 6], i.e. the polygon below; its
% magnitude is the distance to the nearest of the polygon's edges.
function s = pad_distance(x, y)
  px = [-1, 5, 5, 6, 6, -1];
  py = [5, 5, -1, -1, 6, 6];
  d = inf(size(x));
  for k = 1:numel(px)
    ax = px(k); ay = py(k);
    bx = px(mod(k, numel(px)) + 1); by = py(mod(k, numel(px)) + 1);
    ex = bx - ax; ey = by - ay;
    h = max(0, min(1, ((x - ax) * ex + (y - ay) * ey) / (ex ^ 2 + ey ^ 2)));
    d = min(d, sqrt((x - ax - h * ex) .^ 2 + (y - ay - h * ey) .^ 2));
  end
  inside = (x >= -1 & x <= 6 & y >= 5 & y <= 6) | (x >= 5 & x <= 6 & y >= -1 & y <= 6);
  s = d;
  s(~inside) = -d(~inside);
end
